#include "server/service/job_manager.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <system_error>
#include <utility>

#include "server/service/file_digest.h"
#include "server/service/grpc_status.h"
#include "server/service/job_proto.h"
#include "server/service/progress_handoff.h"

namespace hxdem::server {
namespace {

std::string JobDir(const std::string& data_dir, const std::string& id) {
  return (std::filesystem::path(data_dir) / "jobs" / id).string();
}

}  // namespace

Result<int> LowerThreadPriority(int increment) {
  const pid_t tid = gettid();
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, static_cast<id_t>(tid));  // -1 is a valid nice value
  if (current == -1 && errno != 0) {
    return Status::Internal(std::string("cannot read the engine thread's nice value: ") + std::strerror(errno));
  }
  const int target = std::min(current + std::max(increment, 0), 19);
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(tid), target) != 0) {
    return Status::Internal("cannot set the engine thread's nice value to " + std::to_string(target) + ": " +
                            std::strerror(errno));
  }
  return target;
}

Result<std::unique_ptr<JobManager>> JobManager::Start(std::unique_ptr<JobStore> store,
                                                      JobRunner runner,
                                                      JobManagerOptions options) {
  if (!store) return Status::InvalidArgument("JobManager needs a job store; got none");
  if (!runner) return Status::InvalidArgument("JobManager needs a job runner; got none");
  if (options.job_nice < 0 || options.job_nice > 19) {
    return Status::InvalidArgument("job_nice is " + std::to_string(options.job_nice) +
                                   "; give 0 (the server's priority) to 19 (--job-nice)");
  }
  if (options.workers < 1) {
    return Status::InvalidArgument("workers is " + std::to_string(options.workers) +
                                   "; run at least 1 job at a time (--workers 1 or more)");
  }
  std::error_code ec;
  const std::filesystem::path jobs_dir = std::filesystem::path(options.data_dir) / "jobs";
  std::filesystem::create_directories(jobs_dir, ec);
  if (ec) {
    return Status::Internal("cannot create the job directory " + jobs_dir.string() + ": " +
                            ec.message() + "; choose a writable --data-dir");
  }
  // Jobs still RUNNING here were running when the previous server died (a
  // clean shutdown re-queues them itself).
  Result<Recovery> recovered = store->RecoverCrashed(options.max_interruptions);
  if (!recovered.ok()) return recovered.status();

  std::unique_ptr<JobManager> manager(
      new JobManager(std::move(store), std::move(runner), std::move(options)));
  manager->requeued_at_start_ = std::move(recovered->requeued);
  for (const std::string& id : manager->requeued_at_start_) {
    manager->Log("job " + id + " was interrupted by the previous server; queued to run again");
  }
  for (const std::string& id : recovered->failed) {
    Result<JobRecord> r = manager->store_->Get(id);
    manager->Log("job " + id + " FAILED: " + (r.ok() ? r->error : "interrupted too often"));
  }
  {
    std::lock_guard<std::mutex> lock(manager->mu_);
    for (int i = 0; i < manager->options_.workers; ++i) {
      manager->workers_.emplace_back([m = manager.get()] { m->WorkerLoop(); });
    }
    if (manager->options_.retain_days > 0) {
      manager->retention_ = std::thread([m = manager.get()] { m->RetentionLoop(); });
    }
  }
  manager->committer_ = std::thread([m = manager.get()] { m->CommitLoop(); });
  return manager;
}

JobManager::JobManager(std::unique_ptr<JobStore> store, JobRunner runner,
                       JobManagerOptions options)
    : store_(std::move(store)), runner_(std::move(runner)), options_(std::move(options)) {}

JobManager::~JobManager() { Shutdown(); }

void JobManager::Log(const std::string& message) const {
  if (options_.log) {
    options_.log(message);
  } else {
    std::fprintf(stderr, "hxdemd: %s\n", message.c_str());
  }
}

void JobManager::Submit(const v1::Case& c, const std::map<std::string, std::string>& labels,
                        int32_t priority, const std::string& request_id, const std::string& owner,
                        SubmitDone done) {
  JobRecord record;
  record.case_json = casefile::CaseToJson(c);
  record.case_hash = casefile::CaseHash(c);
  record.labels = labels;
  record.priority = priority;
  record.request_id = request_id;
  record.owner = owner;
  {
    std::lock_guard<std::mutex> lock(submit_mu_);
    if (!committer_stopping_) {
      pending_.push_back({std::move(record), std::move(done)});
      submit_cv_.notify_one();
      return;
    }
  }
  done(Status::FailedPrecondition("the server has stopped taking jobs; submit the job again after the restart"));
}

void JobManager::CommitLoop() {
  // A bound on one transaction; a burst beyond it takes a few.
  constexpr size_t kMaxBatch = 256;
  std::unique_lock<std::mutex> lock(submit_mu_);
  for (;;) {
    submit_cv_.wait(lock, [&] { return committer_stopping_ || !pending_.empty(); });
    if (pending_.empty()) return;  // stopping, and everything submitted is written
    std::vector<PendingSubmit> batch;
    while (!pending_.empty() && batch.size() < kMaxBatch) {
      batch.push_back(std::move(pending_.front()));
      pending_.pop_front();
    }
    lock.unlock();
    std::vector<JobRecord> jobs;
    jobs.reserve(batch.size());
    for (PendingSubmit& p : batch) jobs.push_back(std::move(p.record));
    std::vector<Result<NewJobOutcome>> outcomes = store_->CreateBatch(std::move(jobs), options_.max_queued);
    const bool created = std::any_of(outcomes.begin(), outcomes.end(), [](const Result<NewJobOutcome>& o) {
      return o.ok() && o->kind == NewJobOutcome::Kind::kCreated;
    });
    if (created) {
      std::lock_guard<std::mutex> wake(mu_);
      ++wake_seq_;
      wake_cv_.notify_all();
    }
    for (size_t i = 0; i < batch.size(); ++i) batch[i].done(std::move(outcomes[i]));
    lock.lock();
  }
}

Result<GroupRecord> JobManager::SubmitGroup(GroupRecord group, const std::vector<v1::Case>& cases,
                                            const std::vector<std::string>& member_values_json,
                                            const std::map<std::string, std::string>& labels,
                                            int32_t priority, bool* created) {
  std::vector<JobRecord> jobs;
  jobs.reserve(cases.size());
  for (const v1::Case& c : cases) {
    JobRecord record;
    record.case_json = casefile::CaseToJson(c);
    record.case_hash = casefile::CaseHash(c);
    record.labels = labels;
    record.priority = priority;
    record.owner = group.owner;
    jobs.push_back(std::move(record));
  }
  Result<GroupRecord> stored = store_->CreateGroup(std::move(group), jobs, member_values_json, created);
  if (stored.ok()) {
    std::lock_guard<std::mutex> lock(mu_);
    ++wake_seq_;
    wake_cv_.notify_all();
  }
  return stored;
}

Result<GroupRecord> JobManager::GetGroup(const std::string& id) { return store_->GetGroup(id); }

Result<std::optional<GroupRecord>> JobManager::FindGroupByRequestId(const std::string& request_id) {
  return store_->FindGroupByRequestId(request_id);
}

Result<GroupPage> JobManager::ListGroups(const GroupListFilter& filter) { return store_->ListGroups(filter); }

Result<std::optional<JobGroupMembership>> JobManager::GroupOfJob(const std::string& job_id) {
  return store_->GroupOfJob(job_id);
}

Result<int64_t> JobManager::CountQueued() { return store_->CountQueued(); }

Result<std::optional<JobRecord>> JobManager::FindByRequestId(const std::string& request_id) {
  return store_->FindByRequestId(request_id);
}

Result<JobRecord> JobManager::GetRecord(const std::string& id) { return store_->Get(id); }

Result<ListPage> JobManager::List(const ListFilter& filter) {
  return store_->List(filter, JobStore::Fields::kWithoutResults);
}

Result<v1::Job> JobManager::GetJob(const std::string& id, bool with_case) {
  // A Job carries no results (GetResults does): their JSON is not read.
  Result<JobRecord> record = store_->Get(id, JobStore::Fields::kWithoutResults);
  if (!record.ok()) return record.status();
  v1::Job job = JobToProto(record.value(), /*with_case=*/false);
  if (with_case && !record->case_json.empty()) {
    // Parsed once per job (ParsedCaseCache): the parse is most of a GetJob.
    if (std::shared_ptr<const v1::Case> c = parsed_cases_.Get(id, record->case_json)) *job.mutable_case_() = *c;
  }
  if (record->state == JobState::kRunning) {
    std::lock_guard<std::mutex> lock(channels_mu_);
    if (auto gone = unrecorded_.find(id); gone != unrecorded_.end()) {
      v1::Job terminal = gone->second;
      if (with_case) *terminal.mutable_case_() = job.case_();
      return terminal;
    }
    auto it = channels_.find(id);
    if (it != channels_.end()) {
      if (std::optional<v1::Progress> live = it->second->LatestProgress()) {
        *job.mutable_progress() = *live;
      }
    }
  }
  return job;
}

Result<v1::Job> JobManager::Cancel(const std::string& id) {
  Result<JobRecord> record = store_->RequestCancel(id);
  if (!record.ok()) return record.status();
  if (record->state == JobState::kRunning) {
    // The store is written first, so a worker that registers after this
    // lookup sees cancel_requested when it re-reads the job (RunClaimed).
    std::lock_guard<std::mutex> lock(mu_);
    auto it = running_.find(id);
    if (it != running_.end()) {
      it->second->cancelled = true;
      it->second->stop = true;
    }
  } else if (record->state == JobState::kCancelled) {
    PublishStored(id);
    Log("job " + id + " cancelled before it started");
  }
  return JobToProto(record.value(), /*with_case=*/false);
}

Status JobManager::Watch(const std::string& id, JobWatcher* watcher) {
  // channels_mu_ is held across the store read, so a terminal state is either
  // already in the store (sent directly) or published later to the channel
  // (PublishStored takes the same lock after Finish). The store is read even
  // when a channel exists: between Finish and PublishStored the channel still
  // holds the running state, and a watcher of a finished job must get its
  // terminal state alone, not a stale RUNNING first.
  std::lock_guard<std::mutex> lock(channels_mu_);
  if (shutting_down_) {
    watcher->OnClose(ShuttingDownStatus("watch job " + id + " again after the restart"));
    return Status::Ok();
  }
  Result<JobRecord> record = store_->Get(id, JobStore::Fields::kWithoutResults);
  if (!record.ok()) return record.status();
  auto gone = unrecorded_.find(id);
  if (IsTerminal(record->state) || gone != unrecorded_.end()) {
    v1::JobEvent event;
    *event.mutable_job() =
        gone != unrecorded_.end() ? gone->second : JobToProto(record.value(), /*with_case=*/false);
    watcher->OnEvent(event);
    return Status::Ok();
  }
  auto it = channels_.find(id);
  if (it != channels_.end()) {
    it->second->Subscribe(watcher);
    return Status::Ok();
  }
  auto channel = std::make_shared<JobChannel>(JobToProto(record.value(), false),
                                              options_.watch_interval);
  channels_.emplace(id, channel);
  channel->Subscribe(watcher);
  return Status::Ok();
}

void JobManager::Unwatch(const std::string& id, JobWatcher* watcher) {
  std::lock_guard<std::mutex> lock(channels_mu_);
  auto it = channels_.find(id);
  if (it != channels_.end()) it->second->Unsubscribe(watcher);
}

std::shared_ptr<JobChannel> JobManager::ChannelFor(const v1::Job& job) {
  std::lock_guard<std::mutex> lock(channels_mu_);
  auto it = channels_.find(job.id());
  if (it != channels_.end()) return it->second;
  auto channel = std::make_shared<JobChannel>(job, options_.watch_interval);
  // During shutdown the channel is not registered (nobody can watch it).
  if (!shutting_down_) channels_.emplace(job.id(), channel);
  return channel;
}

void JobManager::PublishStored(const std::string& id) {
  Result<JobRecord> record = store_->Get(id, JobStore::Fields::kWithoutResults);
  if (!record.ok()) {
    Log("cannot read job " + id + " back to notify its watchers: " + record.status().message());
    return;
  }
  const v1::Job job = JobToProto(record.value(), /*with_case=*/false);
  std::lock_guard<std::mutex> lock(channels_mu_);
  auto it = channels_.find(id);
  if (it == channels_.end()) return;
  it->second->PublishJob(job);
  if (IsTerminal(record->state)) channels_.erase(it);
}

void JobManager::FinishJob(const std::string& id, JobState state, const std::string& error,
                           const std::string& results_json, const std::string& artifact_path) {
  Status s = store_->Finish(id, state, error, results_json, artifact_path);
  if (s.ok()) {
    Log("job " + id + " " + JobStateName(state) + (error.empty() ? "" : ": " + error));
    PublishStored(id);
    return;
  }
  // Disk full or an I/O error. A FAILED record with the reason is a much
  // smaller write (no results) and may still fit.
  Log("cannot record job " + id + " as " + JobStateName(state) + ": " + s.message());
  const std::string reason = std::string("the run ended ") + JobStateName(state) +
                             " but the server could not record it (" + s.message() +
                             "); free space in the server's data directory and submit again";
  Status fallback = store_->Finish(id, JobState::kFailed, reason, "", "");
  if (fallback.ok()) {
    Log("job " + id + " FAILED: " + reason);
    PublishStored(id);
    return;
  }
  // Nothing can be written. Watchers and GetJob get the FAILED job from
  // memory; the store still says RUNNING, so it runs again after a restart.
  Log("cannot record job " + id + " as FAILED either: " + fallback.message());
  Result<JobRecord> record = store_->Get(id);
  v1::Job job;
  if (record.ok()) {
    job = JobToProto(record.value(), /*with_case=*/false);
  } else {
    job.set_id(id);
  }
  job.set_state(v1::JOB_STATE_FAILED);
  job.set_error(reason + "; the failure could not be recorded either (" + fallback.message() +
                "), so the job runs again when the server restarts");
  job.set_finished_unix_ms(std::chrono::duration_cast<std::chrono::milliseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count());
  std::lock_guard<std::mutex> lock(channels_mu_);
  unrecorded_[id] = job;
  auto it = channels_.find(id);
  if (it == channels_.end()) return;
  it->second->PublishJob(job);
  channels_.erase(it);
}

Result<int64_t> JobManager::Delete(const std::string& id) {
  Result<JobRecord> removed = store_->Delete(id);
  if (!removed.ok()) return removed.status();
  const std::filesystem::path dir = JobDir(options_.data_dir, id);
  int64_t bytes = 0;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file(ec)) bytes += static_cast<int64_t>(it->file_size(ec));
  }
  std::filesystem::remove_all(dir, ec);
  if (ec) Log("job " + id + " deleted, but removing " + dir.string() + " failed: " + ec.message());
  return bytes;
}

Result<int> JobManager::DeleteExpired(int limit) {
  if (options_.retain_days <= 0) return 0;
  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  const int64_t cutoff = now_ms - int64_t{options_.retain_days} * 24 * 3600 * 1000;
  Result<std::vector<std::string>> expired = store_->FinishedBefore(cutoff, limit);
  if (!expired.ok()) return expired.status();
  int deleted = 0;
  for (const std::string& id : expired.value()) {
    Result<int64_t> freed = Delete(id);
    if (!freed.ok()) {
      Log("retention: cannot delete job " + id + ": " + freed.status().message());
      continue;
    }
    ++deleted;
    Log("retention: deleted job " + id + " (finished over " + std::to_string(options_.retain_days) +
        " days ago, " + std::to_string(freed.value()) + " bytes of files)");
  }
  return deleted;
}

void JobManager::RetentionLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!shutting_down_) {
    lock.unlock();
    Result<int> deleted = DeleteExpired();
    if (!deleted.ok()) Log("retention: " + deleted.status().message());
    lock.lock();
    retention_cv_.wait_for(lock, options_.retention_interval, [&] { return shutting_down_.load(); });
  }
}

Result<JobManager::DiskUse> JobManager::Disk() const {
  DiskUse use;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(options_.data_dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code file_ec;
    if (it->is_regular_file(file_ec)) use.data_bytes += static_cast<int64_t>(it->file_size(file_ec));
  }
  if (ec) {
    return Status::Internal("cannot read the data directory " + options_.data_dir + ": " + ec.message());
  }
  const std::filesystem::space_info space = std::filesystem::space(options_.data_dir, ec);
  if (ec) return Status::Internal("cannot stat " + options_.data_dir + ": " + ec.message());
  use.free_bytes = static_cast<int64_t>(space.available);
  return use;
}

Result<std::map<JobState, int64_t>> JobManager::CountByState() { return store_->CountByState(); }

void JobManager::WorkerLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!shutting_down_) {
    const uint64_t seen = wake_seq_;
    lock.unlock();
    Result<std::optional<JobRecord>> claimed = store_->ClaimNext();
    if (claimed.ok() && claimed.value().has_value()) {
      RunClaimed(*claimed.value());
      lock.lock();
      continue;
    }
    if (!claimed.ok()) Log("cannot claim a job: " + claimed.status().message());
    lock.lock();
    wake_cv_.wait_for(lock, options_.poll_interval,
                      [&] { return shutting_down_ || wake_seq_ != seen; });
  }
}

void JobManager::RunClaimed(const JobRecord& record) {
  const std::string& id = record.id;
  auto running = std::make_shared<RunningJob>();
  {
    std::lock_guard<std::mutex> lock(mu_);
    running_[id] = running;
    if (shutting_down_) running->stop = true;
  }
  // A CancelJob between the claim and the registration above found no
  // running entry; it wrote the store first, so the flag is visible here.
  Result<JobRecord> fresh = store_->Get(id);
  if (fresh.ok() && fresh->cancel_requested) {
    running->cancelled = true;
    running->stop = true;
  }

  const std::shared_ptr<JobChannel> channel = ChannelFor(JobToProto(record, false));
  channel->PublishJob(JobToProto(record, false));
  Log("job " + id + " started (attempt " + std::to_string(record.attempts) +
      (record.checkpoint_path.empty() ? ")" : ", from its checkpoint)"));

  // The job's checkpoints: each new one is recorded in the store, which
  // also stops counting the interruptions before it (the job made
  // progress); the file goes when the job is finished. The engine thread
  // hands each one over and waits (ProgressHandOff); this thread records it.
  ProgressHandOff handoff;
  std::string checkpoint_path = record.checkpoint_path;
  JobCheckpoints checkpoints;
  checkpoints.resume_from = record.checkpoint_path;
  checkpoints.saved = [&handoff](const std::string& path) { handoff.OfferCheckpoint(path); };
  checkpoints.log = [this, &id](const std::string& message) { Log("job " + id + ": " + message); };
  // The checkpoint goes with what lies beside it: a job of several replicas
  // keeps each finished replica's results in <checkpoint>.replica-<i>
  // (RunJob). The runner cannot tell a cancel from a shutdown (both stop
  // it) and keeps them for the restart; a job that ended does not need them.
  const auto remove_checkpoint = [&] {
    if (checkpoint_path.empty()) return;
    std::error_code ec;
    std::filesystem::remove(checkpoint_path, ec);
    const std::filesystem::path checkpoint(checkpoint_path);
    const std::string prefix = checkpoint.filename().string() + ".replica-";
    std::vector<std::filesystem::path> beside;
    for (auto it = std::filesystem::directory_iterator(checkpoint.parent_path(), ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
      if (it->path().filename().string().rfind(prefix, 0) == 0) beside.push_back(it->path());
    }
    for (const std::filesystem::path& file : beside) {
      std::error_code rm;
      if (!std::filesystem::remove(file, rm) && rm) {
        Log("job " + id + ": cannot remove " + file.string() + ": " + rm.message());
      }
    }
  };

  auto unregister = [&] {
    std::lock_guard<std::mutex> lock(mu_);
    running_.erase(id);
  };

  v1::Case c;
  if (!MessageFromStoreJson(record.case_json, &c)) {
    unregister();
    FinishJob(id, JobState::kFailed,
              "the stored case of job " + id + " cannot be parsed; submit the case again", "", "");
    return;
  }

  // The engine runs on a thread of its own at the job's priority; it only
  // swaps its reports into `handoff`. This thread (the server's priority)
  // fans them out to the watchers, saves them every persist_interval and
  // records the checkpoints, so no lock another thread waits for is ever
  // held by a thread that may be kept off the cores.
  const ProgressCallback observer = [&handoff](const v1::Progress& proto) { handoff.Offer(proto); };
  // The runner must not throw, but an exception escaping it here would take
  // every job of the server down with it: turn it into this job's failure.
  Result<JobRunOutput> output = Status::Internal("the job runner returned nothing");
  const auto run = [&] {
    if (options_.job_nice > 0) {
      Result<int> nice = LowerThreadPriority(options_.job_nice);
      if (!nice.ok()) Log("job " + id + ": " + nice.status().message() + "; it runs at the server's priority");
    }
    try {
      output = runner_(c, JobDir(options_.data_dir, id), observer, &running->stop, checkpoints);
    } catch (const std::exception& e) {
      output = Status::Internal(std::string("internal error while running the job: ") + e.what());
    } catch (...) {
      output = Status::Internal("internal error while running the job (unknown exception)");
    }
    handoff.Close();
  };
  std::thread engine;
  try {
    engine = std::thread(run);
  } catch (const std::system_error& e) {
    output = Status::Internal(std::string("cannot start the job's engine thread: ") + e.what() +
                              "; the server is out of threads or memory");
    handoff.Close();
  }
  auto last_persist = std::chrono::steady_clock::now();
  for (;;) {
    ProgressHandOff::Taken taken = handoff.Wait();
    for (const auto& start : taken.phase_starts) channel->PublishProgress(*start);
    if (taken.progress) {
      channel->PublishProgress(*taken.progress);
      const auto now = std::chrono::steady_clock::now();
      if (now - last_persist >= options_.persist_interval) {
        last_persist = now;
        Status s = store_->SaveProgress(id, MessageToStoreJson(*taken.progress));
        if (!s.ok()) Log("cannot save the progress of job " + id + ": " + s.message());
      }
    }
    if (taken.checkpoint) {
      checkpoint_path = *taken.checkpoint;
      Status s = store_->SaveCheckpoint(id, checkpoint_path);
      if (!s.ok()) Log("cannot record the checkpoint of job " + id + ": " + s.message());
      handoff.CheckpointRecorded();
    }
    if (taken.closed) break;
  }
  if (engine.joinable()) engine.join();
  unregister();
  // Stopped by the shutdown: the checkpoint stays for the restart.
  if (!(running->stop && !running->cancelled && !output.ok())) remove_checkpoint();

  if (output.ok()) {
    v1::JobResults results = std::move(output->results);
    results.set_job_id(id);
    results.mutable_stats()->set_case_hash(record.case_hash);
    Result<FileDigest> digest = Sha256File(output->artifact_path);
    if (!digest.ok()) {
      FinishJob(id, JobState::kFailed,
                "the run finished but its result file cannot be read: " +
                    digest.status().message(),
                "", "");
      return;
    }
    v1::ArtifactInfo* artifact = results.mutable_artifact();
    artifact->set_filename(std::filesystem::path(output->artifact_path).filename().string());
    artifact->set_size(digest->size);
    artifact->set_sha256(digest->sha256);
    FinishJob(id, JobState::kSucceeded, "", MessageToStoreJson(results), output->artifact_path);
  } else if (running->cancelled) {
    FinishJob(id, JobState::kCancelled, "cancelled by a client request", "", "");
  } else if (running->stop) {
    // Shutdown: the job stays RUNNING; Shutdown() puts it back to QUEUED.
    Log("job " + id + " interrupted by shutdown; it runs again after the restart");
  } else {
    FinishJob(id, JobState::kFailed, output.status().message(), "", "");
  }
}

void JobManager::BeginShutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (shutting_down_) return;
    shutting_down_ = true;
    for (auto& [id, job] : running_) job->stop = true;
  }
  wake_cv_.notify_all();
  retention_cv_.notify_all();
  std::lock_guard<std::mutex> lock(channels_mu_);
  for (auto& [id, channel] : channels_) {
    channel->Close(ShuttingDownStatus("watch job " + id + " again after the restart"));
  }
  channels_.clear();
}

void JobManager::Shutdown() {
  BeginShutdown();
  std::vector<std::thread> workers;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (joined_) return;
    joined_ = true;
    workers.swap(workers_);
  }
  for (std::thread& t : workers) t.join();
  if (retention_.joinable()) retention_.join();
  {
    std::lock_guard<std::mutex> lock(submit_mu_);
    committer_stopping_ = true;
  }
  submit_cv_.notify_all();
  if (committer_.joinable()) committer_.join();
  Result<std::vector<std::string>> requeued = store_->RequeueInterrupted();
  if (!requeued.ok()) {
    Log("cannot re-queue the interrupted jobs (they are re-queued at the next start): " +
        requeued.status().message());
    return;
  }
  for (const std::string& id : requeued.value()) Log("job " + id + " queued to resume at restart");
}

}  // namespace hxdem::server
