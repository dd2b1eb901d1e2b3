#include "server/runner/run_job.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "server/runner/checkpoint_file.h"
#include "hxdem/case/case_file.h"
#include "hxdem/case/results_json.h"
#include "server/runner/results_proto.h"
#include "hxdem/study_checkpoint.h"
#include "server/runner/study_from_case.h"

namespace hxdem::server {
namespace {

// "settling" for Phase::kSettling: the wire enum's name (the one phase
// naming), lower case, without its prefix.
std::string PhaseWord(Phase p) {
  std::string name = v1::Phase_Name(PhaseToProto(p));
  if (name.rfind("PHASE_", 0) == 0) name = name.substr(6);
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return name;
}

// The checkpoint options.resume_from names, if it is there and intact; the
// reason it is not goes to the log.
std::optional<StudyCheckpoint> LoadResume(const RunJobOptions& options, const std::string& case_hash,
                                          const std::function<void(const std::string&)>& log) {
  if (options.resume_from.empty()) return std::nullopt;
  Result<StudyCheckpoint> loaded = ReadCheckpointFile(options.resume_from, case_hash);
  if (!loaded.ok()) {
    log(loaded.status().code() == Status::Code::kNotFound
            ? "no checkpoint at " + options.resume_from + "; starting from zero"
            : "checkpoint unusable, starting from zero: " + loaded.status().message());
    return std::nullopt;
  }
  std::ostringstream o;
  o << "resuming from checkpoint " << options.resume_from << " (" << PhaseWord(loaded->phase) << ", step "
    << loaded->sim.step << ")";
  log(o.str());
  return std::move(loaded).value();
}

}  // namespace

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
  const std::string case_hash = casefile::CaseHash(c);
  const auto log = [&options](const std::string& m) {
    if (options.log) options.log(m);
  };

  // Checkpoints: due by wall time, by steps, or because the run is being
  // stopped; written atomically; a failed write is logged, not fatal.
  using Clock = std::chrono::steady_clock;
  StudyCheckpointing checkpoints;
  Clock::time_point last_checkpoint = Clock::now();
  int64_t next_step = 0;
  bool holding = false, stopped_checkpoint = false;
  if (!options.checkpoint_path.empty()) {
    checkpoints.due = [&](int64_t step) {
      if (holding) return false;
      if (stop && stop->load() && !stopped_checkpoint) return stopped_checkpoint = true;
      const auto now = Clock::now();
      const bool by_steps = options.checkpoint_every_steps > 0 && step >= next_step;
      const bool by_time = options.checkpoint_minutes > 0 &&
                           std::chrono::duration<double>(now - last_checkpoint).count() >=
                               60.0 * options.checkpoint_minutes;
      if (!by_steps && !by_time) return false;
      last_checkpoint = now;
      next_step = step + options.checkpoint_every_steps;
      return true;
    };
    checkpoints.save = [&](const StudyCheckpoint& s) {
      Result<int64_t> bytes = WriteCheckpointFile(options.checkpoint_path, s, case_hash);
      if (!bytes.ok()) {
        log("cannot write the checkpoint (the run goes on without it): " + bytes.status().message());
        return;
      }
      if (options.on_checkpoint) options.on_checkpoint(options.checkpoint_path, bytes.value());
      if (!options.hold_after_checkpoint.empty() && options.hold_after_checkpoint == PhaseWord(s.phase)) {
        holding = true;
        log(std::string("holding after the checkpoint of phase ") + PhaseWord(s.phase) + " (test)");
        while (!(stop && stop->load())) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    };
  }
  const std::optional<StudyCheckpoint> resume = LoadResume(options, case_hash, log);
  checkpoints.resume = resume ? &*resume : nullptr;
  Result<StudyResult> study = RunStudy(config, relay, stop, checkpoints);
  if (!study.ok() && resume && study.status().code() == Status::Code::kInvalidArgument) {
    // Intact but not of this study after all (e.g. written by a build with
    // another particle layout): start again from zero.
    log("the checkpoint does not fit this study (" + study.status().message() + "); starting from zero");
    checkpoints.resume = nullptr;
    study = RunStudy(config, relay, stop, checkpoints);
  }
  const auto remove_checkpoint = [&] {
    if (!options.checkpoint_path.empty()) std::remove(options.checkpoint_path.c_str());
  };
  if (!study.ok()) {
    if (study.status().code() != Status::Code::kCancelled) remove_checkpoint();
    return study.status();
  }

  auto report = [&](Phase phase, double fraction) {
    if (!observer) return;
    Progress p = last;
    p.phase = phase;
    p.fraction = std::max(p.fraction, fraction);
    p.eta_seconds = phase == Phase::kDone ? 0.0 : -1.0;
    observer(p);
  };
  report(Phase::kWriting, 0.99);
  const std::string summary_json =
      casefile::JobResultsToJson(ResultsToProto(study.value(), /*job_id=*/"", case_hash));
  Result<JobOutputs> written = WriteJobOutputs(std::move(study).value(), config, casefile::CaseToJson(c),
                                               case_hash, summary_json, out_dir);
  if (written.ok()) {
    remove_checkpoint();
    report(Phase::kDone, 1.0);
  }
  return written;
}

}  // namespace hxdem::server
