// Pooling the results of one case run as N replicas (numerics.replicas:
// seeds seed, seed + 1, ..., seed + N - 1). The one home of the pooling
// arithmetic: summary.json (results_proto.h) and the HDF5 file
// (results_h5.h) both take their pooled numbers from PoolReplicas.
//
// What is pooled how (hxdem.v1.JobResults says the same to a reader):
//   - tracers: every replica's, in replica order, each keeping its RT (its
//     time over its own replica's mean time: RT is the dimensionless number
//     the replicas share, the mean time varies with the seed);
//   - RT profile: RtProfile (hxdem/analysis.h) of the pooled tracers, so the
//     count, mean, min, max and the bootstrap interval are over all of them;
//     censored tracers summed; mean_censored_at_stop counts each censored
//     tracer at its own replica's stop time (each replica's value weighted by
//     its tracers in the bin);
//   - tracers_total, tracers_out summed; mean_residence_time the mean time of
//     every tracer that left;
//   - regions (vx, vz, solid fraction) and voidages: the mean over replicas
//     and the between-replica standard error s / sqrt(N), s the sample
//     standard deviation (N - 1 in the denominator) of the replica values:
//     the replicas are independent, so this error needs no batching (it
//     replaces each run's batch-means error in the same fields,
//     RegionVelocity::*_std_error and VoidageResult::std_error); region and
//     voidage samples summed;
//   - mass balance: the mean over replicas of measured, expected and
//     relative error;
//   - stats: steps (settle, discharge, total) and wall time summed;
//     settle_time and discharge_physical_time the mean; particle-steps per
//     second over the whole job; the rest (particles, dt, K, threads,
//     engine) replica 0's, equal in all;
//   - the averaging window: replica 0's (each replica averaged over its own
//     window, which its own results give).
// The field grid, flux series, snapshots, trajectories and final state are
// not pooled (PooledResults leaves them empty): the result file keeps
// replica 0's (results_h5.h says why).
#pragma once

#include <cstdint>
#include <vector>

#include "hxdem/study.h"

namespace hxdem::server {

// Mean of `values` and its standard error s / sqrt(n) (sample standard
// deviation s, n - 1 in its denominator); the error is NaN below two
// values, both are NaN for none. A NaN value makes both NaN.
struct MeanAndError {
  double mean = 0.0;
  double std_error = 0.0;
};
MeanAndError MeanOverReplicas(const std::vector<double>& values);

struct PooledResults {
  int replicas = 0;
  // The pooled tables (stats, tracers, rt_profile, regions, voidages, flux
  // and the tracer counts), the regions' and voidages' std_error fields
  // holding the between-replica errors; field, flux_series, patterns,
  // trajectories and final_state are empty.
  StudyResult tables;
  std::vector<int32_t> tracer_replica;  // parallel to tables.tracers: the replica (0-based) of each
};

// REQUIRES: at least one run, all of one case but for the seed (so the same
// RT bins, regions, voidage areas and flux planes, in the same order; RunJob
// guarantees it).
PooledResults PoolReplicas(const std::vector<StudyResult>& runs);

// True if `r`'s region and voidage tables are those of `c`'s areas, name for
// name and in order. A replica's result kept from an earlier process of the
// same case (RunJob's resume) need not be: a build that made other default
// regions (narrow beds lost MFRL/MFRR at 94b221a) wrote it, and pooling it
// row by row would mix areas or read past a table's end.
bool HasTheAreasOf(const StudyResult& r, const StudyConfig& c);

}  // namespace hxdem::server
