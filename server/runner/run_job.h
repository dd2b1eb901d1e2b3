// The shared "run one job" path: hxdem-run and the server (hxdemd) both call
// RunJob, so a job gives the same files whichever way it was started.
//
// The files it leaves are described in job_outputs.h.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "hxdem/common/status.h"
#include "hxdem/study.h"
#include "hxdem/v1/case.pb.h"
#include "server/runner/job_outputs.h"

namespace hxdem::server {

// Overrides of the case's settings by whoever runs it (CLI flags, server
// configuration). Defaults change nothing.
struct RunJobOptions {
  int threads = -1;           // >= 0: engine threads (0: all cores) instead of the case's
  int64_t max_particles = 0;  // > 0: refuse fills above this instead of the case's limit

  // Checkpoints (checkpoint_file.h). With a path, the study's whole state is
  // written there atomically every checkpoint_minutes of wall time, every
  // checkpoint_every_steps time steps (> 0; for tests), and once more when
  // `stop` is raised (a shutdown keeps its work). The file is removed when
  // the run ends any other way than stopped (finished or failed).
  std::string checkpoint_path;
  double checkpoint_minutes = 10.0;  // <= 0: not by wall time
  int64_t checkpoint_every_steps = 0;
  // Resume from this checkpoint file when it is there and intact (this
  // case, this engine build, checksum); otherwise the run starts from zero
  // and `log` says why.
  std::string resume_from;
  // Called after each checkpoint is on disk, with its path and size.
  std::function<void(const std::string& path, int64_t bytes)> on_checkpoint;
  std::function<void(const std::string& message)> log;  // operational messages; empty: none
  // Tests only: after the first checkpoint of this phase ("filling",
  // "settling", "discharging"), take no more and wait until `stop` (a test
  // can then kill the process in that phase, a checkpoint on disk).
  std::string hold_after_checkpoint;
};

// Converts the validated case (StudyConfigFromCase), runs hxdem::RunStudy
// with `observer` and `stop`, then writes DIR/results.h5, DIR/results.xmf and
// DIR/summary.json, creating DIR if needed. Progress phase kWriting is
// reported while writing and kDone once the files are in place.
// REQUIRES: `c` passed casefile::ValidateCase.
// Errors: kInvalidArgument if the converted configuration breaks a
// precondition of the engine (CheckStudyConfig; a bug, as the case passed
// ValidateCase), kCancelled when `stop` became true
// during the study, the engine's status if the study failed, kInternal if a
// file cannot be written (message names the path).
// Thread safety: may run on several threads at once for different out_dirs
// (HDF5 writes are serialized inside).
Result<JobOutputs> RunJob(const hxdem::v1::Case& c, const std::string& out_dir,
                          const ProgressObserver& observer, const std::atomic<bool>* stop);
Result<JobOutputs> RunJob(const hxdem::v1::Case& c, const std::string& out_dir,
                          const RunJobOptions& options, const ProgressObserver& observer,
                          const std::atomic<bool>* stop);

}  // namespace hxdem::server
