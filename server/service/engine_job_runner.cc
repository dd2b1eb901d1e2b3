#include "server/service/engine_job_runner.h"

#include <utility>

#include "hxdem/case/case_file.h"
#include "results_proto.h"  // server/runner/

namespace hxdem::server {

JobRunner EngineJobRunner(RunJobOptions options) {
  return [options](const v1::Case& c, const std::string& out_dir, const ProgressCallback& progress,
                   const std::atomic<bool>* stop) -> Result<JobRunOutput> {
    const ProgressObserver observer = [&progress](const Progress& p) { progress(ProgressToProto(p)); };
    Result<JobOutputs> outputs = RunJob(c, out_dir, options, observer, stop);
    if (!outputs.ok()) return outputs.status();
    return JobRunOutput{std::move(outputs->h5_path),
                        ResultsToProto(outputs->result, "", casefile::CaseHash(c))};
  };
}

}  // namespace hxdem::server
