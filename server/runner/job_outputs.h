// The file set of a finished job, written into one output directory:
//   results.h5    the HDF5 result file (layout in results_h5.h)
//   results.xmf   XDMF sidecar for ParaView (xdmf.h)
//   summary.json  the results as protobuf JSON of hxdem.v1.JobResults (the
//                 same document as `hxdem results --json`), written last:
//                 its presence means the other two are complete
// Each file is written atomically (temp file, fsync, rename).
#pragma once

#include <string>
#include <vector>

#include "hxdem/common/status.h"
#include "hxdem/study.h"
#include "server/runner/replica_pool.h"

namespace hxdem::server {

inline constexpr const char* kResultsH5Name = "results.h5";
inline constexpr const char* kResultsXmfName = "results.xmf";
inline constexpr const char* kSummaryJsonName = "summary.json";

struct JobOutputs {
  std::string h5_path, xmf_path, summary_json_path;
  std::string summary_json;  // the text of summary.json
};

// Writes the three output files of a finished study into `out_dir`
// (created if needed). The second half of RunJob (run_job.h), apart so that
// the file set can be tested and regenerated without the engine.
// `summary_json` is the text of summary.json (casefile::JobResultsToJson of
// the result, made by RunJob: this library knows no protos).
Result<JobOutputs> WriteJobOutputs(const StudyResult& result, const StudyConfig& config,
                                   const std::string& case_json, const std::string& case_hash,
                                   const std::string& summary_json, const std::string& out_dir,
                                   const std::vector<std::string>& area_notes = {});

// The same for a job of several replicas: results.h5 by WriteReplicaResultsH5
// (results_h5.h), results.xmf of replica 0. REQUIRES: `pooled` =
// PoolReplicas(replicas), `config` replica 0's.
Result<JobOutputs> WriteJobOutputs(const std::vector<StudyResult>& replicas, const PooledResults& pooled,
                                   const StudyConfig& config, const std::string& case_json,
                                   const std::string& case_hash, const std::string& summary_json,
                                   const std::string& out_dir, const std::vector<std::string>& area_notes = {});

}  // namespace hxdem::server
