// The production JobRunner: the shared "run one job" path of the local runner
// (server/runner/run_job.h), so hxdemd and hxdem-run produce the same files.
// Kept apart from the rest of hxdem_service so the service can be built and
// tested without linking the engine.
#pragma once

#include "run_job.h"  // server/runner/
#include "server/service/job_manager.h"

namespace hxdem::server {

// Calls RunJob(case, out_dir, options, observer, stop) and hands its HDF5
// path and StudyResult to the JobManager. `options` carries the server's
// overrides (hxdemd --threads, --max-particles).
JobRunner EngineJobRunner(RunJobOptions options);

}  // namespace hxdem::server
