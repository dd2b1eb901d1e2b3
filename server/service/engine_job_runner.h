// The production JobRunner: the shared "run one job" path of the local runner
// (server/runner/run_job.h), so hxdemd and hxdem-run produce the same files.
// The one file of server/service/ that sees the engine's types: kept apart
// from hxdem_service (its own library, hxdem_engine_job_runner) so the
// service builds, and is tested, without the engine or its headers.
#pragma once

#include "server/runner/run_job.h"  // server/runner/
#include "server/service/job_manager.h"

namespace hxdem::server {

// The job's checkpoint file in its directory.
inline constexpr const char* kCheckpointFileName = "checkpoint.hxck";

// Calls RunJob(case, out_dir, options, progress, stop) and hands its HDF5
// path and results (one run's or pooled over the case's replicas,
// translated to protos by the runner: results_proto.h) to the JobManager. `options` carries the server's overrides (hxdemd
// --threads, --max-particles) and the checkpoint interval (hxdemd
// --checkpoint-minutes); checkpoints go to OUT_DIR/checkpoint.hxck, and the
// run resumes from the one the JobCheckpoints name.
JobRunner EngineJobRunner(RunJobOptions options);

}  // namespace hxdem::server
