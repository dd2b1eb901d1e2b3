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
#include "hxdem/v1/service.pb.h"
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
  // can then kill the process in that phase, a checkpoint on disk). In a job
  // of several replicas: in the last replica, the others being finished.
  std::string hold_after_checkpoint;
};

// What a finished job leaves: its files, and the results summary.json holds.
struct JobRun {
  std::string h5_path, xmf_path, summary_json_path;
  // One run's results, or, for numerics.replicas > 1, the pooled results
  // with each replica's own (hxdem.v1.JobResults); no job id, no artifact.
  v1::JobResults results;
};

// Progress of the whole job as the wire gives it (ProgressToProto, with
// replica / replicas and a fraction and ETA over all replicas).
using JobProgressObserver = std::function<void(const v1::Progress&)>;

// Converts the validated case (StudyConfigFromCase), runs hxdem::RunStudy
// with `observer` and `stop` once per replica (numerics.replicas, seeds
// seed, seed + 1, ..., one after another), then writes DIR/results.h5,
// DIR/results.xmf and DIR/summary.json, creating DIR if needed. Progress
// phase kWriting is reported while writing and kDone once the files are in
// place.
//
// Replicas and checkpoints: with a checkpoint path, each finished replica's
// results are written beside it (checkpoint path + ".replica-<i>", i from
// 0) and on_checkpoint is called; a run resumed from that path keeps every
// finished replica found there, in order, and resumes the next one from the
// checkpoint if it is that replica's. The replica files go with the
// checkpoint when the job ends other than stopped. One replica: no replica
// file, the checkpoint as without replicas.
//
// REQUIRES: `c` passed casefile::ValidateCase.
// Errors: kInvalidArgument if the converted configuration breaks a
// precondition of the engine (CheckStudyConfig; a bug, as the case passed
// ValidateCase), kCancelled when `stop` became true during the job (the
// replicas left do not run), the engine's status if a study failed,
// kInternal if a file cannot be written (message names the path).
// Thread safety: may run on several threads at once for different out_dirs
// (HDF5 writes are serialized inside).
Result<JobRun> RunJob(const hxdem::v1::Case& c, const std::string& out_dir, const JobProgressObserver& observer,
                      const std::atomic<bool>* stop);
Result<JobRun> RunJob(const hxdem::v1::Case& c, const std::string& out_dir, const RunJobOptions& options,
                      const JobProgressObserver& observer, const std::atomic<bool>* stop);

}  // namespace hxdem::server
