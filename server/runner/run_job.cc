#include "run_job.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "hxdem/case/case_file.h"
#include "hxdem/case/results_json.h"
#include "results_proto.h"
#include "study_from_case.h"

namespace hxdem::server {
Result<JobOutputs> RunJob(const hxdem::v1::Case& c, const std::string& out_dir,
                          const ProgressObserver& observer, const std::atomic<bool>* stop) {
  return RunJob(c, out_dir, RunJobOptions{}, observer, stop);
}

Result<JobOutputs> RunJob(const hxdem::v1::Case& c, const std::string& out_dir,
                          const RunJobOptions& options, const ProgressObserver& observer,
                          const std::atomic<bool>* stop) {
  StudyConfig config = StudyConfigFromCase(c);
  if (options.threads >= 0) config.threads = options.threads;
  if (options.max_particles > 0) config.max_particles = options.max_particles;
  // Remembers the last progress so the writing phase can repeat its counts.
  Progress last;
  const ProgressObserver relay = [&](const Progress& p) {
    last = p;
    if (observer) observer(p);
  };
  Result<StudyResult> study = RunStudy(config, relay, stop);
  if (!study.ok()) return study.status();

  auto report = [&](Phase phase, double fraction) {
    if (!observer) return;
    Progress p = last;
    p.phase = phase;
    p.fraction = std::max(p.fraction, fraction);
    p.eta_seconds = phase == Phase::kDone ? 0.0 : -1.0;
    observer(p);
  };
  report(Phase::kWriting, 0.99);
  const std::string case_hash = casefile::CaseHash(c);
  const std::string summary_json =
      casefile::JobResultsToJson(ResultsToProto(study.value(), /*job_id=*/"", case_hash));
  Result<JobOutputs> written = WriteJobOutputs(std::move(study).value(), config, casefile::CaseToJson(c),
                                               case_hash, summary_json, out_dir);
  if (written.ok()) report(Phase::kDone, 1.0);
  return written;
}

}  // namespace hxdem::server
