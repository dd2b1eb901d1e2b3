#include "server/service/engine_job_runner.h"

#include <utility>


namespace hxdem::server {

JobRunner EngineJobRunner(RunJobOptions options) {
  return [options](const v1::Case& c, const std::string& out_dir, const ProgressObserver& observer,
            const std::atomic<bool>* stop) -> Result<JobRunOutput> {
    Result<JobOutputs> outputs = RunJob(c, out_dir, options, observer, stop);
    if (!outputs.ok()) return outputs.status();
    return JobRunOutput{std::move(outputs->h5_path), std::move(outputs->result)};
  };
}

}  // namespace hxdem::server
