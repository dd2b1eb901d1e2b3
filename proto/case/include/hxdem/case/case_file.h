// Case files: parse, validate, serialize and hash hxdem.v1.Case.
//
// A case file is a hxdem.v1.Case in protobuf's JSON mapping (lowerCamelCase
// names; see proto/hxdem/v1/case.proto for every field and its unit). This
// library depends on the generated proto code only, never on the engine, so
// the client can check a case offline (`hxdem validate`).
//
// Field paths in violations use the JSON names, e.g. "exchanger.fillHeight",
// "tubes[3].x", "materials.particleWall.restitution".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hxdem/common/bed_formulas.h"
#include "hxdem/common/status.h"
#include "hxdem/v1/case.pb.h"

namespace hxdem::casefile {

// One problem in a case. `field` is a path like "tubes[3].x" ("" when the
// problem is not tied to one field, e.g. a JSON syntax error); `description`
// says what is wrong AND how to fix it.
struct Violation {
  std::string field;
  std::string description;
};

// Resource limits a case must respect (a server's or the CLI's settings).
// The fastest simulated baffle (baffle.speed x timeScale) a case may ask
// for [m/s]. A particle falling freely over one 40 mm diameter reaches
// sqrt(2 g d) = 0.89 m/s: a baffle much faster than that runs away from the
// bed, which then falls after it instead of flowing densely (the reduced
// exchanger of tests/engine/study_phases_test.cc lost 30-40 % of its flux at
// 1.2 m/s). Time scaling is only valid while the flow stays dense.
inline constexpr double kMaxScaledBaffleSpeed = 1.0;

// The fastest insertion speed of a poured fill [m/s]: a sphere thrown down
// faster than this hits the bed harder than a free fall of 1.3 m, which is
// no longer a pour (a sphere reaches 2 m/s in a fall of 0.2 m).
inline constexpr double kMaxInsertionSpeed = 5.0;

// The most replicas (numerics.replicas) one job may run: as many as a sweep
// has variants (kMaxSweepVariants), since a job of N replicas is the work of
// N jobs run one after another.
inline constexpr int kMaxReplicas = 100;

struct Limits {
  int64_t max_particles = bed::kDefaultMaxParticles;
  int64_t max_steps = 50'000'000;
  // Largest estimated peak memory of a run [bytes] (EstimatePeakMemory);
  // 0: DefaultMaxJobMemory().
  int64_t max_job_memory = 0;
};

// Half of this machine's physical memory [bytes]: the default of
// Limits::max_job_memory.
int64_t DefaultMaxJobMemory();

// A case's estimated peak memory [bytes] and the case field that drives it:
// particles with their neighbour lists, the field grid (four accumulators
// per cell), tracked trajectories and tracer-layer snapshots over the
// expected discharge. An estimate for refusing absurd cases, not a budget.
struct MemoryEstimate {
  int64_t bytes = 0;
  std::string driver;  // e.g. "analysis.fieldDx/fieldDz"
};
MemoryEstimate EstimatePeakMemory(const hxdem::v1::Case& c);

// A parsed case, or every problem that kept it from parsing.
using CaseOrViolations = Result<hxdem::v1::Case, std::vector<Violation>>;

// Parses a case from JSON. Unknown fields are errors (a misspelt field must
// not silently take its default), each with its path.
CaseOrViolations ParseCaseJson(const std::string& json);

// Reads and parses the file at `path`. An unreadable file gives a violation
// naming the path.
CaseOrViolations LoadCaseFile(const std::string& path);

// Returns EVERY problem found (never stops at the first); empty: valid. The
// checks run on the case with defaults applied (WithDefaults), so an absent
// field is checked at its default value.
std::vector<Violation> ValidateCase(const hxdem::v1::Case& c, const Limits& limits);

// One violation per line: "field: description" (just the description when
// field is empty). No trailing newline.
std::string FormatViolations(const std::vector<Violation>& violations);

// "PATH is not a valid case (N problems):" and then FormatViolations: how the
// tools that read a case file (hxdem, hxdem-run) report one that does not
// parse or validate.
std::string InvalidCaseMessage(const std::string& path, const std::vector<Violation>& violations);

// Canonical JSON of the case as given (defaults NOT applied): lowerCamelCase,
// fields in field-number order, two-space indentation. Parses back to an
// equal message.
std::string CaseToJson(const hxdem::v1::Case& c);

// Stable hash of the case as given: FNV-1a 64 over the deterministic binary
// serialization, as 16 lowercase hex digits. Equal messages give equal
// hashes on every platform and run; any change of a set field changes it.
std::string CaseHash(const hxdem::v1::Case& c);

// Particles the fill would make: bed::FillCount (bed volume from the baffle
// to the fill height, less the tubes below the fill height, x 0.6 random
// packing / mean sphere volume, truncated), the same formula and so the same
// count as the engine's fill (hxdem::FillCount). Uses defaults for absent
// fields; 0 for a degenerate geometry.
int64_t EstimateParticleCount(const hxdem::v1::Case& c);

// Time steps the job would take: (a poured fill's expected time + settle
// max time + expected discharge time) / dt, all simulated, for each of
// numerics.replicas runs (each replica pours its own fill). A pour
// takes bed::PourTimeEstimate: one batch period per batch of
// bed::PourBatchSize over the whole cross-section. The expected discharge lasts until the top of
// the tracer band has passed the outlet, with 25 % margin for the slowest
// tracers, capped at the stop time. dt is the explicit dt or dt_fraction x
// the Rayleigh time of the smallest particle. 0 for a degenerate case.
int64_t EstimateStepCount(const hxdem::v1::Case& c);

}  // namespace hxdem::casefile
