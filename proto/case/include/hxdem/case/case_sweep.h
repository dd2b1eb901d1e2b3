// Parameter sweeps: one base case and a few case fields, each with a list of
// values; the sweep is every combination (the Cartesian product), one case
// per combination ("variant").
//
// A swept field is named by a dotted path of the JSON names a case file uses
// (cases/README.md): "timeScale", "tubeGrid.diameter", "numerics.seed",
// "tubes[1].x", "tubeGrid.rowZ[0]". It must end at one scalar: a number,
// bool, string or enum (by name, e.g. "ROLLING_MODEL_EPSD"), or one element
// of a list of numbers. Values are text parsed as that field's JSON type, so
// "0.12" for a double, "300" for an integer, "true" for a bool.
//
// Both the server (SubmitSweep) and the CLI (`hxdem validate --sweep`) use
// this, so a sweep is checked the same way offline and on submission.
#pragma once

#include <string>
#include <vector>

#include "hxdem/case/case_file.h"
#include "hxdem/v1/case.pb.h"

namespace hxdem::casefile {

// At most this many variants per sweep: a sweep is a design study, not a
// batch system, and every variant is validated before any is queued.
inline constexpr int kMaxSweepVariants = 100;

struct SweepAxis {
  std::string field;                // dotted JSON path, e.g. "tubeGrid.diameter"
  std::vector<std::string> values;  // as typed, e.g. {"0.10", "0.12"}
};

struct SweepVariant {
  hxdem::v1::Case c;                // the base case with this variant's values set
  std::vector<std::string> values;  // one per axis, in axis order, as given
};

// Sets the field at `path` in `c` to `value` parsed as the field's type.
// InvalidArgument says what is wrong and how to fix it (e.g. the fields that
// do exist at that level, or the type the field takes).
Status SetCaseField(hxdem::v1::Case* c, const std::string& path, const std::string& value);

// The variants of a sweep, or every problem that keeps it from being one.
using SweepOrViolations = Result<std::vector<SweepVariant>, std::vector<Violation>>;

// The product of `axes` over `base`, in nested-loop order (the last axis
// varies fastest). A problem with the axes themselves (no axes, an empty or
// repeated field or value, a path that names no scalar case field, a value
// of the wrong type, more than kMaxSweepVariants variants) is a violation
// with field "sweep[i]" (the axis index). The variants are NOT validated
// here; see ValidateSweep.
SweepOrViolations ExpandSweep(const hxdem::v1::Case& base, const std::vector<SweepAxis>& axes);

// "timeScale=1000, tubeGrid.diameter=0.10": a variant named by its values.
std::string VariantName(const std::vector<SweepAxis>& axes, const std::vector<std::string>& values);

// Expands the sweep and validates every variant with ValidateCase and
// `limits`, the checks a single submission gets: the variants when all are
// valid, else every problem. A variant's violations keep their field path
// and start their description with the variant's name:
// "variant 2 of 4 (timeScale=0.5, tubeGrid.diameter=0.12): ...".
SweepOrViolations ValidateSweep(const hxdem::v1::Case& base, const std::vector<SweepAxis>& axes,
                                const Limits& limits);

}  // namespace hxdem::casefile
