// Helpers shared by the estimates and the validator; not part of the API.
#pragma once

#include "hxdem/v1/case.pb.h"

namespace hxdem::casefile {

// Rayleigh time of the smallest particle, pi R sqrt(rho/G) / (0.1631 nu +
// 0.8766) [s]; 0 if the material or size is not positive.
double RayleighTimeOfCase(const hxdem::v1::Case& c);
// The explicit dt, else dt_fraction x Rayleigh time [s].
double TimeStepOfCase(const hxdem::v1::Case& c);
// Expected simulated discharge time [s] (see EstimateStepCount).
double ExpectedDischargeTime(const hxdem::v1::Case& c);
// Expected simulated time of a poured fill (bed::PourTimeEstimate) [s]; 0
// for the lattice.
double ExpectedFillTime(const hxdem::v1::Case& c);
// Time steps of the whole job from those of one run: x numerics.replicas
// (the replicas run one after another). 0 stays 0 (bed::StepEstimate's
// "degenerate or not finite"); at most 9e18.
int64_t AllReplicas(const hxdem::v1::Case& d, int64_t steps_per_run);

}  // namespace hxdem::casefile
