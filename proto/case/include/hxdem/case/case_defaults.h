// The one place where case defaults are applied.
//
// Every default documented in proto/hxdem/v1/case.proto is filled in here, so
// the validator, the study builder (server/runner/study_from_case.cc) and
// anything that displays a case agree on what an absent field means.
#pragma once

#include "hxdem/v1/case.pb.h"

namespace hxdem::casefile {

// Returns `c` with every absent optional scalar and message set to its
// documented default: materials (paper Table 1), monodisperse 0.04 m
// particles, the reference exchanger, baffle, tracer band (one mean diameter
// below the inlet), numerics, settle, stop, output and analysis scalars
// (including the default-region widths). Explicit values are kept as given,
// even invalid ones: validate the result, not the input. Idempotent.
// Not filled: tubes (none by default), RT bins, regions and voidage areas
// (empty means "use the defaults", which need the engine's geometry helpers).
hxdem::v1::Case WithDefaults(const hxdem::v1::Case& c);

// Mean particle diameter by number, sum f_i d_i [m] (defaults applied).
double MeanDiameter(const hxdem::v1::Case& c);
// Largest and smallest class diameters [m] (defaults applied).
double MaxDiameter(const hxdem::v1::Case& c);
double MinDiameter(const hxdem::v1::Case& c);

}  // namespace hxdem::casefile
