#include "server/runner/job_outputs.h"

#include <filesystem>
#include <functional>
#include <system_error>
#include <utility>

#include "server/runner/atomic_file.h"
#include "server/runner/results_h5.h"
#include "server/runner/xdmf.h"

namespace hxdem::server {
namespace {

// The file set, with the HDF5 file written by `write_h5(path)` and the XDMF
// sidecar of `particles` (the run whose particle data the file holds).
Result<JobOutputs> WriteFileSet(const std::function<Status(const std::string&)>& write_h5,
                                const StudyResult& particles, const StudyConfig& config,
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

  Status s = write_h5(out.h5_path);
  if (!s.ok()) return s;
  s = WriteXdmf(particles, config, kResultsH5Name, out.xmf_path);
  if (!s.ok()) return s;
  out.summary_json = summary_json;
  s = WriteFileAtomically(out.summary_json_path, out.summary_json);
  if (!s.ok()) return s;
  return out;
}

}  // namespace

Result<JobOutputs> WriteJobOutputs(const StudyResult& result, const StudyConfig& config,
                                   const std::string& case_json, const std::string& case_hash,
                                   const std::string& summary_json, const std::string& out_dir,
                                   const std::vector<std::string>& area_notes) {
  return WriteFileSet(
      [&](const std::string& path) {
        return WriteResultsH5(result, config, case_json, case_hash, path, area_notes);
      },
      result, config, summary_json, out_dir);
}

Result<JobOutputs> WriteJobOutputs(const std::vector<StudyResult>& replicas, const PooledResults& pooled,
                                   const StudyConfig& config, const std::string& case_json,
                                   const std::string& case_hash, const std::string& summary_json,
                                   const std::string& out_dir, const std::vector<std::string>& area_notes) {
  if (replicas.empty()) return Status::InvalidArgument("no replica results to write (runner bug: report it)");
  return WriteFileSet(
      [&](const std::string& path) {
        return WriteReplicaResultsH5(replicas, pooled, config, case_json, case_hash, path, area_notes);
      },
      replicas.front(), config, summary_json, out_dir);
}

}  // namespace hxdem::server
