#include "server/service/engine_job_runner.h"

#include <filesystem>
#include <utility>

namespace hxdem::server {

JobRunner EngineJobRunner(RunJobOptions options) {
  return [options](const v1::Case& c, const std::string& out_dir, const ProgressCallback& progress,
                   const std::atomic<bool>* stop,
                   const JobCheckpoints& checkpoints) -> Result<JobRunOutput> {
    RunJobOptions run = options;
    if (run.checkpoint_minutes > 0 || run.checkpoint_every_steps > 0) {
      run.checkpoint_path = (std::filesystem::path(out_dir) / kCheckpointFileName).string();
      std::error_code ec;
      std::filesystem::create_directories(out_dir, ec);  // RunJob makes it too, after the study
    }
    run.resume_from = checkpoints.resume_from;
    run.on_checkpoint = [&checkpoints](const std::string& path, int64_t) {
      if (checkpoints.saved) checkpoints.saved(path);
    };
    run.log = checkpoints.log;
    Result<JobRun> outputs = RunJob(c, out_dir, run, progress, stop);
    if (!outputs.ok()) return outputs.status();
    return JobRunOutput{std::move(outputs->h5_path), std::move(outputs->results)};
  };
}

}  // namespace hxdem::server
