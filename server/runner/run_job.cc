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

#include "hxdem/case/case_defaults.h"
#include "hxdem/case/case_file.h"
#include "hxdem/case/results_json.h"
#include "hxdem/study_checkpoint.h"
#include "server/runner/checkpoint_file.h"
#include "server/runner/replica_pool.h"
#include "server/runner/results_proto.h"
#include "server/runner/study_from_case.h"

namespace hxdem::server {
namespace {

using Clock = std::chrono::steady_clock;

// "settling" for Phase::kSettling: the wire enum's name (the one phase
// naming), lower case, without its prefix.
std::string PhaseWord(Phase p) {
  std::string name = v1::Phase_Name(PhaseToProto(p));
  if (name.rfind("PHASE_", 0) == 0) name = name.substr(6);
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return name;
}

// The replicas of one job and where their files go.
struct Replicas {
  int count = 1;
  std::string case_hash;

  // What a checkpoint of replica i is stamped with: the case hash alone for
  // a one-run job (its checkpoints are those of a job without replicas), so
  // a checkpoint is never taken for another replica's.
  std::string CheckpointStamp(int i) const {
    return count == 1 ? case_hash : case_hash + " replica " + std::to_string(i);
  }
  std::string ResultStamp(int i) const { return case_hash + " replica-result " + std::to_string(i); }
  static std::string ResultPath(const std::string& checkpoint, int i) {
    return checkpoint + ".replica-" + std::to_string(i);
  }
  // "replica 2/3: " in a job of several replicas, else "".
  std::string Prefix(int i) const {
    return count == 1 ? "" : "replica " + std::to_string(i + 1) + "/" + std::to_string(count) + ": ";
  }
};

// The checkpoint options.resume_from names, if it is there, intact and of
// replica `i`; the reason it is not goes to the log.
std::optional<StudyCheckpoint> LoadResume(const RunJobOptions& options, const Replicas& replicas, int i,
                                          const std::function<void(const std::string&)>& log) {
  if (options.resume_from.empty()) return std::nullopt;
  Result<StudyCheckpoint> loaded = ReadCheckpointFile(options.resume_from, replicas.CheckpointStamp(i));
  if (!loaded.ok()) {
    log(replicas.Prefix(i) +
        (loaded.status().code() == Status::Code::kNotFound
             ? "no checkpoint at " + options.resume_from + "; starting from zero"
             : "checkpoint unusable, starting from zero: " + loaded.status().message()));
    return std::nullopt;
  }
  std::ostringstream o;
  o << replicas.Prefix(i) << "resuming from checkpoint " << options.resume_from << " ("
    << PhaseWord(loaded->phase) << ", step " << loaded->sim.step << ")";
  log(o.str());
  return std::move(loaded).value();
}

// The finished replicas a resumed job of several replicas keeps: those whose
// result files lie beside options.resume_from, intact, from replica 0 on.
std::vector<StudyResult> LoadFinishedReplicas(const RunJobOptions& options, const Replicas& replicas,
                                              const StudyConfig& config,
                                              const std::function<void(const std::string&)>& log) {
  std::vector<StudyResult> done;
  if (replicas.count == 1 || options.resume_from.empty()) return done;
  for (int i = 0; i < replicas.count; ++i) {
    const std::string path = Replicas::ResultPath(options.resume_from, i);
    Result<StudyResult> r = ReadReplicaResultFile(path, replicas.ResultStamp(i));
    if (!r.ok()) {
      if (r.status().code() != Status::Code::kNotFound) {
        log(replicas.Prefix(i) + "finished results unusable, running it again: " + r.status().message());
      }
      break;
    }
    if (!HasTheAreasOf(r.value(), config)) {
      log(replicas.Prefix(i) + "finished results unusable, running it again: their regions or voidage areas "
                               "are not this study's (" + path + ")");
      break;
    }
    log(replicas.Prefix(i) + "finished before; its results are kept (" + path + ")");
    done.push_back(std::move(r).value());
  }
  return done;
}

// Drops what the result file keeps of replica 0 only (results_h5.h): the
// particle snapshots, trajectories and final state, the bulk of a result.
// A finished replica then costs little memory while the next one runs.
void KeepTablesOnly(StudyResult* r) {
  r->patterns = {};
  r->trajectories = {};
  r->final_state = {};
}

// `s` with `prefix` before its message (same code).
Status Prefixed(const Status& s, const std::string& prefix) {
  const std::string m = prefix + s.message();
  switch (s.code()) {
    case Status::Code::kOk: return s;
    case Status::Code::kInvalidArgument: return Status::InvalidArgument(m);
    case Status::Code::kNotFound: return Status::NotFound(m);
    case Status::Code::kAlreadyExists: return Status::AlreadyExists(m);
    case Status::Code::kFailedPrecondition: return Status::FailedPrecondition(m);
    case Status::Code::kCancelled: return Status::Cancelled(m);
    case Status::Code::kInternal: return Status::Internal(m);
  }
  return Status::Internal(m);
}

}  // namespace

Result<JobRun> RunJob(const hxdem::v1::Case& c, const std::string& out_dir, const JobProgressObserver& observer,
                      const std::atomic<bool>* stop) {
  return RunJob(c, out_dir, RunJobOptions{}, observer, stop);
}

Result<JobRun> RunJob(const hxdem::v1::Case& c, const std::string& out_dir, const RunJobOptions& options,
                      const JobProgressObserver& observer, const std::atomic<bool>* stop) {
  std::vector<std::string> area_notes;  // what the default areas leave out, for the log and the results
  StudyConfig base = StudyConfigFromCase(c, &area_notes);
  if (options.threads >= 0) base.threads = options.threads;
  if (options.max_particles > 0) base.max_particles = options.max_particles;
  Replicas replicas;
  replicas.count = std::max(casefile::WithDefaults(c).numerics().replicas(), 1);
  replicas.case_hash = casefile::CaseHash(c);
  const auto log = [&options](const std::string& m) {
    if (options.log) options.log(m);
  };
  const auto stopped = [stop] { return stop != nullptr && stop->load(); };

  // Said once, before any work: a reader of the log sees why a region is
  // missing from the tables (the results carry the same lines).
  for (const std::string& n : area_notes) log("analysis: " + n);
  std::vector<StudyResult> runs = LoadFinishedReplicas(options, replicas, base, log);
  int replica = static_cast<int>(runs.size());  // the one running

  // Progress: the engine's, of the running replica, as the job's. The
  // fraction and ETA cover every replica; a replica still to run is taken
  // to last as long as the finished ones did on average (or, while none
  // has finished, as long as this one: its time so far plus its ETA).
  v1::Progress last;  // the latest report, for the writing phase
  Clock::time_point replica_start = Clock::now();
  const ProgressObserver relay = [&](const Progress& p) {
    v1::Progress out = ProgressToProto(p);
    if (replicas.count > 1) {
      const int n = replicas.count;
      out.set_replica(replica + 1);
      out.set_replicas(n);
      out.set_fraction((replica + p.fraction) / n);
      double per_run = -1.0;
      if (!runs.empty()) {
        per_run = 0.0;
        for (const StudyResult& r : runs) per_run += r.stats.wall_seconds / static_cast<double>(runs.size());
      } else if (p.eta_seconds >= 0) {
        per_run = std::chrono::duration<double>(Clock::now() - replica_start).count() + p.eta_seconds;
      }
      out.set_eta(p.eta_seconds < 0 || per_run < 0 ? -1.0 : p.eta_seconds + (n - 1 - replica) * per_run);
    }
    last = out;
    if (observer) observer(out);
  };

  // Checkpoints: due by wall time, by steps, or because the run is being
  // stopped; written atomically; a failed write is logged, not fatal.
  StudyCheckpointing checkpoints;
  Clock::time_point last_checkpoint = Clock::now();
  int64_t next_step = 0;
  bool holding = false, stopped_checkpoint = false;
  if (!options.checkpoint_path.empty()) {
    checkpoints.due = [&](int64_t step) {
      if (holding) return false;
      if (stopped() && !stopped_checkpoint) return stopped_checkpoint = true;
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
      Result<int64_t> bytes =
          WriteCheckpointFile(options.checkpoint_path, s, replicas.CheckpointStamp(replica));
      if (!bytes.ok()) {
        log("cannot write the checkpoint (the run goes on without it): " + bytes.status().message());
        return;
      }
      if (options.on_checkpoint) options.on_checkpoint(options.checkpoint_path, bytes.value());
      if (!options.hold_after_checkpoint.empty() && options.hold_after_checkpoint == PhaseWord(s.phase) &&
          replica == replicas.count - 1) {
        holding = true;
        log(std::string("holding after the checkpoint of phase ") + PhaseWord(s.phase) + " (test)");
        while (!stopped()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    };
  }
  // The checkpoint and the finished replicas' files: kept when the job is
  // stopped (a shutdown keeps its work), removed when it ends otherwise.
  const auto remove_checkpoint = [&] {
    if (options.checkpoint_path.empty()) return;
    std::remove(options.checkpoint_path.c_str());
    if (replicas.count == 1) return;
    for (int i = 0; i < replicas.count; ++i) {
      std::remove(Replicas::ResultPath(options.checkpoint_path, i).c_str());
    }
  };

  // Only the first replica this call runs can resume from the checkpoint:
  // a later one starts after a replica that ran here, from zero.
  const int resumable = replica;
  for (; replica < replicas.count; ++replica) {
    if (stopped()) return Status::Cancelled(replicas.Prefix(replica) + "stopped before it began");
    StudyConfig config = base;
    config.seed = base.seed + static_cast<uint64_t>(replica);
    replica_start = last_checkpoint = Clock::now();
    next_step = 0;
    const std::optional<StudyCheckpoint> resume =
        replica == resumable ? LoadResume(options, replicas, replica, log) : std::nullopt;
    checkpoints.resume = resume ? &*resume : nullptr;
    Result<StudyResult> study = RunStudy(config, relay, stop, checkpoints);
    if (!study.ok() && resume && study.status().code() == Status::Code::kInvalidArgument) {
      // Intact but not of this study after all (e.g. written by a build with
      // another particle layout): start again from zero.
      log(replicas.Prefix(replica) + "the checkpoint does not fit this study (" + study.status().message() +
          "); starting from zero");
      checkpoints.resume = nullptr;
      study = RunStudy(config, relay, stop, checkpoints);
    }
    if (!study.ok()) {
      if (study.status().code() != Status::Code::kCancelled) remove_checkpoint();
      return Prefixed(study.status(), replicas.Prefix(replica));
    }
    runs.push_back(std::move(study).value());
    if (replicas.count == 1) break;
    if (replica > 0) KeepTablesOnly(&runs.back());
    if (!options.checkpoint_path.empty()) {
      // The finished replica is kept, then the checkpoint it outdates goes.
      const std::string path = Replicas::ResultPath(options.checkpoint_path, replica);
      Result<int64_t> bytes = WriteReplicaResultFile(path, runs.back(), replicas.ResultStamp(replica));
      if (!bytes.ok()) {
        log(replicas.Prefix(replica) + "cannot keep its results (a resumed job would run it again): " +
            bytes.status().message());
      } else {
        std::remove(options.checkpoint_path.c_str());
        if (options.on_checkpoint) options.on_checkpoint(options.checkpoint_path, bytes.value());
      }
    }
  }

  auto report = [&](Phase phase, double fraction) {
    if (!observer) return;
    v1::Progress p = last;
    p.set_phase(PhaseToProto(phase));
    p.set_fraction(std::max(p.fraction(), fraction));
    p.set_eta(phase == Phase::kDone ? 0.0 : -1.0);
    observer(p);
  };
  report(Phase::kWriting, 0.99);
  // `base` is replica 0's configuration (its seed is the case's).
  JobRun run;
  const auto add_notes = [&area_notes](v1::JobResults* r) {
    for (const std::string& n : area_notes) r->add_area_notes(n);
  };
  const Result<JobOutputs> written = [&]() -> Result<JobOutputs> {
    if (replicas.count == 1) {
      run.results = ResultsToProto(runs.front(), /*job_id=*/"", replicas.case_hash, base.seed);
      add_notes(&run.results);
      return WriteJobOutputs(runs.front(), base, casefile::CaseToJson(c), replicas.case_hash,
                             casefile::JobResultsToJson(run.results), out_dir, area_notes);
    }
    const PooledResults pooled = PoolReplicas(runs);
    run.results = PooledResultsToProto(runs, pooled, /*job_id=*/"", replicas.case_hash, base.seed);
    add_notes(&run.results);
    // Each replica's entry too: it is what a run of its seed alone gives.
    for (v1::JobResults& r : *run.results.mutable_replicas()) add_notes(&r);
    return WriteJobOutputs(runs, pooled, base, casefile::CaseToJson(c), replicas.case_hash,
                           casefile::JobResultsToJson(run.results), out_dir, area_notes);
  }();
  if (!written.ok()) return written.status();
  remove_checkpoint();
  run.h5_path = written->h5_path;
  run.xmf_path = written->xmf_path;
  run.summary_json_path = written->summary_json_path;
  report(Phase::kDone, 1.0);
  return run;
}

}  // namespace hxdem::server
