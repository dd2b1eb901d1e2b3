#include "server/runner/job_outputs.h"

#include <filesystem>
#include <system_error>
#include <utility>

#include "server/runner/atomic_file.h"
#include "server/runner/results_h5.h"
#include "server/runner/xdmf.h"

namespace hxdem::server {

Result<JobOutputs> WriteJobOutputs(StudyResult result, const StudyConfig& config,
                                   const std::string& case_json, const std::string& case_hash,
                                   const std::string& summary_json, const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    return Status::Internal("cannot create the output directory '" + out_dir +
                            "': " + ec.message() + " (choose a writable --out directory)");
  }
  const std::filesystem::path dir(out_dir);
  JobOutputs out;
  out.h5_path = (dir / kResultsH5Name).string();
  out.xmf_path = (dir / kResultsXmfName).string();
  out.summary_json_path = (dir / kSummaryJsonName).string();

  Status s = WriteResultsH5(result, config, case_json, case_hash, out.h5_path);
  if (!s.ok()) return s;
  s = WriteXdmf(result, config, kResultsH5Name, out.xmf_path);
  if (!s.ok()) return s;
  out.summary_json = summary_json;
  s = WriteFileAtomically(out.summary_json_path, out.summary_json);
  if (!s.ok()) return s;
  out.result = std::move(result);
  return out;
}

}  // namespace hxdem::server
