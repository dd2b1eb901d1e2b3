// The HDF5 result file of a study (one file per job).
//
// Layout (every dataset carries a string attribute "unit"; "1" means
// dimensionless, "count" a number of things, "id" an identifier):
//   /                       attrs: format "hxdem-results", format_version,
//                           engine_version, case_hash, case_json, time_scale
//   /h5md                   attr version [1, 1]; /h5md/author (name),
//                           /h5md/creator (name, version)   -- H5MD 1.1
//   /particles/tracers/position/{step,time,value}
//                           tracer-layer snapshots, value [frame][tracer][3];
//                           step is the snapshot index (the engine does not
//                           report step numbers for snapshots); a tracer
//                           that had left is NaN (see tracer_frames.h)
//   /particles/tracers/id   [tracer]
//   /particles/tracers/box, /particles/final/box   H5MD box (dimension, boundary, edges)
//   /particles/bed/{position,velocity}/{step,time,value}, /particles/bed/id,
//                           /particles/bed/tracer (1 for tracers): every
//                           particle at the same snapshot times, value
//                           [frame][particle][3] (since version 2)
//   /particles/final/{position,velocity,radius,id,tags}   state at the end
//   /observables/residence/{id,x0,time,rt}         per tracer
//   /observables/rt_profile/{label,x0,x1,count,mean,min,max,ci95_low,ci95_high,
//                            censored,mean_censored_at_stop}
//   /observables/averaging_window   attrs requested_start, requested_end, start,
//                           end, shortened, inlet_z, margin, surface_below_at,
//                           surface_at_end, samples, error_batches,
//                           correlation_time, note: the time the fields,
//                           regions, voidages and mass balance average over
//                           (hxdem::AveragingWindow); {surface_time,
//                           surface_z} the bed surface at every field sample
//   /fields/{vx,vz,solid_fraction,slow_cell} [nz][nx], attrs nx,nz,x0,z0,dx,dz,samples
//   /fields/x [nx], /fields/z [nz]                 cell centres
//   /trajectories/<id>/{time,position}
//   /regions/{name,vx,vz,area,solid_fraction,vx_std_error,vz_std_error,
//            solid_fraction_std_error,samples}     parallel 1-D datasets
//   /voidage/{name,voidage,std_error,samples}
//   /mass_balance/{z,measured,expected,relative_error}
//   /mass_balance/series/{time,measured,expected}  the flux in every sample
//                           window, measured [window][plane] (since version 2)
//   /geometry               attrs width, height, depth, baffle_z0,
//                           slow_cell_threshold; tubes/{x,z,radius};
//                           regions/ and voidage_areas/ as {name} plus
//                           {rects [rect][4] = x0 x1 z0 z1, owner [rect] =
//                           index into name} (since version 2);
//                           area_notes [note]: what the default areas left
//                           out or cut at a wall, and why (JobResults.
//                           area_notes; absent when nothing was)
//   /run                    attrs: run statistics and key configuration
// Times are physical (simulated x K) and velocities physical (simulated / K);
// the groups holding them carry the attribute time_scale = K.
//
// A job of N > 1 replicas (numerics.replicas; WriteReplicaResultsH5) has the
// same layout, so every reader of a one-run file reads it, and:
//   /                       attr replicas = N
//   /observables, /regions, /voidage, /mass_balance, /run
//                           the pooled tables (replica_pool.h), with
//                           /observables/residence/replica [tracer] and
//                           /regions/{vx,vz,solid_fraction}_std_error (the
//                           between-replica errors); attr "pooled" says how
//   /particles/..., /fields, /trajectories, /mass_balance/series,
//   /observables/averaging_window
//                           replica 0's (attr replica = 0); results.xmf
//                           shows them
//   /replicas/<i>/{observables,fields,regions,voidage,mass_balance,run}
//                           replica i's own tables, field grid, flux series
//                           and run statistics (seed = seed + i)
// Why replica 0's particle data and not every replica's: the snapshots are
// the bulk of the file (every particle at every pattern time), a reader
// looks at one bed's flow pattern, and the statistics the replicas exist for
// are all in the tables; the XDMF sidecar then stays one valid collection.
#pragma once

#include <string>
#include <vector>

#include "hxdem/common/status.h"
#include "hxdem/study.h"
#include "server/runner/replica_pool.h"

namespace hxdem::server {

// 2: adds /particles/bed, /mass_balance/series and /geometry; nothing of
// version 1 changed, so a version-1 reader reads a version-2 file.
inline constexpr int kResultsFormatVersion = 2;

// Writes the result file to `path` atomically: the data go to
// TempPathFor(path), which is closed, fsynced and renamed to `path`. On error
// no temporary file is left behind and `path` is untouched.
// `case_json` is the case definition of record (canonical JSON), `case_hash`
// its hash; both are stored as root attributes for provenance. `area_notes`
// (StudyConfigFromCase's) go to /geometry/area_notes.
Status WriteResultsH5(const StudyResult& r, const StudyConfig& c, const std::string& case_json,
                      const std::string& case_hash, const std::string& path,
                      const std::vector<std::string>& area_notes = {});

// The file of a job of several replicas (layout above), as WriteResultsH5
// writes: `replicas` in seed order (replica 0 with its particle data),
// `pooled` = PoolReplicas(replicas), `c` the configuration of replica 0.
Status WriteReplicaResultsH5(const std::vector<StudyResult>& replicas, const PooledResults& pooled,
                             const StudyConfig& c, const std::string& case_json, const std::string& case_hash,
                             const std::string& path, const std::vector<std::string>& area_notes = {});

}  // namespace hxdem::server
