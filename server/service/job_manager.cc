#include "server/service/job_manager.h"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <utility>

#include "server/service/file_digest.h"
#include "server/service/grpc_status.h"
#include "server/service/job_proto.h"

namespace hxdem::server {
namespace {

std::string JobDir(const std::string& data_dir, const std::string& id) {
  return (std::filesystem::path(data_dir) / "jobs" / id).string();
}

}  // namespace

Result<std::unique_ptr<JobManager>> JobManager::Start(std::unique_ptr<JobStore> store,
                                                      JobRunner runner,
                                                      JobManagerOptions options) {
  if (!store) return Status::InvalidArgument("JobManager needs a job store; got none");
  if (!runner) return Status::InvalidArgument("JobManager needs a job runner; got none");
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
  Result<std::vector<std::string>> requeued = store->RequeueInterrupted();
  if (!requeued.ok()) return requeued.status();

  std::unique_ptr<JobManager> manager(
      new JobManager(std::move(store), std::move(runner), std::move(options)));
  manager->requeued_at_start_ = std::move(requeued.value());
  for (const std::string& id : manager->requeued_at_start_) {
    manager->Log("job " + id + " was interrupted by the previous server; queued to run again");
  }
  {
    std::lock_guard<std::mutex> lock(manager->mu_);
    for (int i = 0; i < manager->options_.workers; ++i) {
      manager->workers_.emplace_back([m = manager.get()] { m->WorkerLoop(); });
    }
  }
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

Result<JobRecord> JobManager::Submit(const v1::Case& c,
                                     const std::map<std::string, std::string>& labels,
                                     int32_t priority, const std::string& request_id,
                                     const std::string& owner, bool* created) {
  JobRecord record;
  record.case_json = casefile::CaseToJson(c);
  record.case_hash = casefile::CaseHash(c);
  record.labels = labels;
  record.priority = priority;
  record.request_id = request_id;
  record.owner = owner;
  Result<JobRecord> stored = store_->Create(std::move(record), created);
  if (stored.ok()) {
    std::lock_guard<std::mutex> lock(mu_);
    ++wake_seq_;
    wake_cv_.notify_one();
  }
  return stored;
}

Result<int64_t> JobManager::CountQueued() { return store_->CountQueued(); }

Result<std::optional<JobRecord>> JobManager::FindByRequestId(const std::string& request_id) {
  return store_->FindByRequestId(request_id);
}

Result<JobRecord> JobManager::GetRecord(const std::string& id) { return store_->Get(id); }

Result<ListPage> JobManager::List(const ListFilter& filter) { return store_->List(filter); }

Result<v1::Job> JobManager::GetJob(const std::string& id, bool with_case) {
  Result<JobRecord> record = store_->Get(id);
  if (!record.ok()) return record.status();
  v1::Job job = JobToProto(record.value(), with_case);
  if (record->state == JobState::kRunning) {
    std::lock_guard<std::mutex> lock(channels_mu_);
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
  Result<JobRecord> record = store_->Get(id);
  if (!record.ok()) return record.status();
  if (IsTerminal(record->state)) {
    v1::JobEvent event;
    *event.mutable_job() = JobToProto(record.value(), /*with_case=*/false);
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
  Result<JobRecord> record = store_->Get(id);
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
  if (!s.ok()) {
    // The job stays RUNNING in the store and runs again after a restart.
    Log("cannot record job " + id + " as " + JobStateName(state) + ": " + s.message());
  } else {
    Log("job " + id + " " + JobStateName(state) + (error.empty() ? "" : ": " + error));
  }
  PublishStored(id);
}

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
  Log("job " + id + " started (attempt " + std::to_string(record.attempts) + ")");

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
  const double time_scale = c.has_time_scale() ? c.time_scale() : 1.0;

  auto last_persist = std::chrono::steady_clock::now();
  const ProgressObserver observer = [&](const Progress& p) {
    const v1::Progress proto = ProgressToProto(p, time_scale);
    channel->PublishProgress(proto);
    const auto now = std::chrono::steady_clock::now();
    if (now - last_persist >= options_.persist_interval) {
      last_persist = now;
      Status s = store_->SaveProgress(id, MessageToStoreJson(proto));
      if (!s.ok()) Log("cannot save the progress of job " + id + ": " + s.message());
    }
  };

  // The runner must not throw, but an exception escaping it here would take
  // every job of the server down with it: turn it into this job's failure.
  Result<JobRunOutput> output = Status::Internal("the job runner returned nothing");
  try {
    output = runner_(c, JobDir(options_.data_dir, id), observer, &running->stop);
  } catch (const std::exception& e) {
    output = Status::Internal(std::string("internal error while running the job: ") + e.what());
  } catch (...) {
    output = Status::Internal("internal error while running the job (unknown exception)");
  }
  unregister();

  if (output.ok()) {
    v1::JobResults results = ResultsToProto(output->result, id, record.case_hash);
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
  Result<std::vector<std::string>> requeued = store_->RequeueInterrupted();
  if (!requeued.ok()) {
    Log("cannot re-queue the interrupted jobs (they are re-queued at the next start): " +
        requeued.status().message());
    return;
  }
  for (const std::string& id : requeued.value()) Log("job " + id + " queued to resume at restart");
}

}  // namespace hxdem::server
