// JobManager: the queue between the gRPC service and the simulations.
//
// It owns the JobStore, a fixed pool of worker threads that claim QUEUED jobs
// and run them (the simulation never runs on a gRPC thread), the stop flag of
// every running job, and one JobChannel per watched or running job.
//
// Submissions are group-committed: Submit hands the job to one committer
// thread and returns; the committer writes everything that arrived meanwhile
// in one store transaction (JobStore::CreateBatch), so a burst of Submits
// shares one fsync instead of queueing one each behind the store's lock, and
// no gRPC thread waits for the disk.
//
// Workers wake on Submit (condition variable) and poll the store every
// poll_interval, so jobs queued by another process or re-queued at start are
// picked up too. A job's engine runs on a thread of its own, at a lower CPU
// priority (job_nice), and hands its progress to the worker thread without
// taking a lock (ProgressHandOff); the worker sends it to the job's channel
// at most every watch_interval and to the store every persist_interval.
//
// Shutdown (SIGTERM): running jobs are stopped through their stop flag and
// put back to QUEUED, not cancelled or failed; the next start runs them again
// from their last checkpoint, or from the beginning when they have none (the
// engine is deterministic and a checkpoint holds the whole state, so the
// results are those of an uninterrupted run). After a crash the same happens
// in Start(), via JobStore::RecoverCrashed, which counts the interruption and
// fails a job the server died under max_interruptions times since its last
// checkpoint. A job's checkpoint file, and the finished replicas' result
// files beside it, are removed once the job is finished (cancelled and
// failed included).
//
// A failed write at the end of a job (disk full, I/O error) never leaves its
// watchers hanging: the manager records FAILED with the reason instead, and
// if even that cannot be written it publishes the FAILED job from memory.
//
// Thread safety: every public method may be called from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hxdem/case/case_file.h"
#include "hxdem/common/status.h"
#include "hxdem/v1/service.pb.h"
#include "server/service/case_cache.h"
#include "server/service/job_channel.h"
#include "server/store/job_store.h"

namespace hxdem::server {

// What one finished run leaves behind.
struct JobRunOutput {
  std::string artifact_path;  // the HDF5 result file DownloadArtifact serves
  v1::JobResults results;     // the tables GetResults serves (job id, case hash
                              // and artifact are filled in by the JobManager)
};

// Receives a running job's progress, K included (called on the job's thread).
using ProgressCallback = std::function<void(const v1::Progress&)>;

// Runs one job's study into `out_dir` (created by the runner if needed).
// Contract as hxdem::server::RunJob (server/runner/run_job.h): polls `stop`
// and returns kCancelled soon after it becomes true; calls `progress` from
// the calling thread. Injected so tests can run the service without the
// engine; the production runner is EngineJobRunner (engine_job_runner.h),
// which translates the engine's types in the runner (results_proto.h).
//
// `checkpoints` names the job's last checkpoint (JobRecord::checkpoint_path;
// "" when it has none), which the runner resumes from if it can, and is told
// of each new one: the manager records it in the store (SaveCheckpoint).
struct JobCheckpoints {
  std::string resume_from;
  std::function<void(const std::string& path)> saved;  // a checkpoint is on disk at `path`
  std::function<void(const std::string& message)> log;  // the server log, prefixed with the job
};
using JobRunner = std::function<Result<JobRunOutput>(
    const v1::Case& c, const std::string& out_dir, const ProgressCallback& progress,
    const std::atomic<bool>* stop, const JobCheckpoints& checkpoints)>;

struct JobManagerOptions {
  std::string data_dir = "var/hxdem";  // job outputs go to <data_dir>/jobs/<id>/
  int workers = 1;                     // jobs run at once, >= 1
  int64_t max_queued = 1000;           // SubmitJob refuses beyond this many QUEUED jobs
  casefile::Limits limits;             // case limits (particles, steps)
  std::chrono::milliseconds watch_interval{250};    // progress events to watchers
  std::chrono::milliseconds persist_interval{2000}; // progress snapshots to the store
  std::chrono::milliseconds poll_interval{1000};    // idle workers re-check the store
  // A job the server died under this many times is FAILED, not run again
  // (JobStore::RecoverCrashed); 0: no cap.
  int max_interruptions = 3;
  // Finished jobs older than this are deleted (record and files); 0: kept.
  int retain_days = 0;
  std::chrono::milliseconds retention_interval{std::chrono::hours(1)};  // how often to look
  // Each job's engine runs on a thread of its own (the worker thread waits
  // for it and relays its progress, ProgressHandOff), whose nice value is
  // this much above the server's (capped at 19); the threads the engine
  // starts (OpenMP) inherit it. So a running job leaves the cores to the
  // RPC and committer threads when both want them. 0: the server's priority.
  int job_nice = 0;
  // Operational messages (job started/finished/failed); empty: stderr.
  std::function<void(const std::string&)> log;
};

// Raises the calling thread's nice value by `increment` (capped at 19), as
// JobManagerOptions::job_nice does for a job's engine thread; the threads it
// creates afterwards inherit it. The nice value now in force, or why it
// could not be changed.
Result<int> LowerThreadPriority(int increment);

class JobManager {
 public:
  // Takes over `store`, re-queues the jobs a previous process left RUNNING,
  // creates <data_dir>/jobs and starts the workers. kInvalidArgument for bad
  // options, kInternal if the directory cannot be created.
  static Result<std::unique_ptr<JobManager>> Start(std::unique_ptr<JobStore> store,
                                                   JobRunner runner, JobManagerOptions options);
  ~JobManager();  // Shutdown()
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  const JobManagerOptions& options() const { return options_; }
  // Ids that Start() put back to QUEUED.
  const std::vector<std::string>& requeued_at_start() const { return requeued_at_start_; }

  // Deletes finished job `id` (JobStore::Delete) and its directory; the
  // bytes of files removed.
  Result<int64_t> Delete(const std::string& id);
  // Deletes the finished jobs older than retain_days (at most `limit` of
  // them); how many. The retention thread calls it every retention_interval.
  Result<int> DeleteExpired(int limit = 1000);

  struct DiskUse {
    int64_t data_bytes = 0;  // the data directory's files (database, job files)
    int64_t free_bytes = 0;  // available to this process on its file system
  };
  Result<DiskUse> Disk() const;
  Result<std::map<JobState, int64_t>> CountByState();

  // What became of a Submit: JobStore::CreateBatch's outcome of the job.
  using SubmitDone = std::function<void(Result<NewJobOutcome>)>;
  // Hands a job for `c` to the committer and returns at once. The committer
  // writes it with whatever else was submitted meanwhile (one transaction),
  // wakes a worker, and calls `done` on its own thread: kCreated, kExisting
  // for a request_id already used (idempotent retry, or a reuse the caller
  // refuses), kQueueFull beyond options().max_queued QUEUED jobs, or the
  // store's error. `owner` is stored with the job (JobRecord::owner).
  // REQUIRES: `c` passed casefile::ValidateCase. Submissions made before
  // Shutdown() joins the committer are all written; later ones get
  // kFailedPrecondition.
  void Submit(const v1::Case& c, const std::map<std::string, std::string>& labels, int32_t priority,
              const std::string& request_id, const std::string& owner, SubmitDone done);
  // Queues one job per case of `cases` as the members of `group` (request_id,
  // owner, spec_json and spec_hash read from it; member i gets
  // member_values_json[i]) in one store transaction, and wakes the workers.
  // REQUIRES: every case passed casefile::ValidateCase. Idempotent per
  // non-empty request_id (JobStore::CreateGroup).
  Result<GroupRecord> SubmitGroup(GroupRecord group, const std::vector<v1::Case>& cases,
                                  const std::vector<std::string>& member_values_json,
                                  const std::map<std::string, std::string>& labels, int32_t priority,
                                  bool* created);
  Result<GroupRecord> GetGroup(const std::string& id);
  Result<std::optional<GroupRecord>> FindGroupByRequestId(const std::string& request_id);
  Result<GroupPage> ListGroups(const GroupListFilter& filter);
  // See JobStore::GroupOfJob.
  Result<std::optional<JobGroupMembership>> GroupOfJob(const std::string& job_id);
  Result<int64_t> CountQueued();
  // See JobStore::FindByRequestId.
  Result<std::optional<JobRecord>> FindByRequestId(const std::string& request_id);

  // The job with its latest progress (live from the channel while it runs).
  Result<v1::Job> GetJob(const std::string& id, bool with_case);
  Result<JobRecord> GetRecord(const std::string& id);
  // ListJobs' page: the jobs without their results (a Job carries none).
  Result<ListPage> List(const ListFilter& filter);

  // QUEUED: CANCELLED at once. RUNNING: raises the job's stop flag; the
  // worker marks it CANCELLED when the engine returns (within ~0.2 s).
  Result<v1::Job> Cancel(const std::string& id);

  // Subscribes `watcher` to job `id`: it at once receives the current Job;
  // for a finished job that is the terminal Job and nothing more. kNotFound
  // for an unknown id. During shutdown the watcher gets OnClose instead.
  Status Watch(const std::string& id, JobWatcher* watcher);
  // Detaches `watcher` (a no-op if it is not subscribed).
  void Unwatch(const std::string& id, JobWatcher* watcher);

  // Stops claiming, raises every running job's stop flag and ends every watch
  // stream with UNAVAILABLE. Returns at once.
  void BeginShutdown();
  // BeginShutdown, waits for the workers, and puts the interrupted jobs back
  // to QUEUED. Idempotent.
  void Shutdown();
  bool shutting_down() const { return shutting_down_.load(); }

 private:
  struct RunningJob {
    std::atomic<bool> stop{false};       // the engine's stop flag
    std::atomic<bool> cancelled{false};  // stop was raised by CancelJob
  };

  JobManager(std::unique_ptr<JobStore> store, JobRunner runner, JobManagerOptions options);
  void WorkerLoop();
  void RunClaimed(const JobRecord& record);
  // Finish() in the store, then publish the new state to the watchers.
  void FinishJob(const std::string& id, JobState state, const std::string& error,
                 const std::string& results_json, const std::string& artifact_path);
  // Sends the job's stored state to its channel, if it has one; a terminal
  // state retires the channel.
  void PublishStored(const std::string& id);
  std::shared_ptr<JobChannel> ChannelFor(const v1::Job& job);
  void Log(const std::string& message) const;
  void RetentionLoop();
  // The committer thread: writes pending submissions in batches.
  void CommitLoop();

  const std::unique_ptr<JobStore> store_;
  const JobRunner runner_;
  const JobManagerOptions options_;
  std::vector<std::string> requeued_at_start_;

  std::atomic<bool> shutting_down_{false};
  std::mutex mu_;  // guards running_, wake_seq_, workers_, joined_
  std::condition_variable wake_cv_;
  std::condition_variable retention_cv_;  // wakes the retention thread at shutdown
  uint64_t wake_seq_ = 0;  // bumped by Submit; workers wait for a change
  std::map<std::string, std::shared_ptr<RunningJob>> running_;
  std::vector<std::thread> workers_;
  std::thread retention_;
  bool joined_ = false;

  // GetJob's parsed cases (16 MiB of JSON at most), so that a client polling
  // a job does not pay the JSON parse on every call. Locks only itself.
  ParsedCaseCache parsed_cases_{size_t{16} << 20};

  // Lock order: channels_mu_ before any channel's lock; never mu_ inside it.
  std::mutex channels_mu_;
  std::map<std::string, std::shared_ptr<JobChannel>> channels_;
  // Jobs whose end could not be written to the store at all (disk full, I/O
  // error): the terminal Job watchers and GetJob see. The store still says
  // RUNNING, so the job runs again after a restart. Guarded by channels_mu_.
  std::map<std::string, v1::Job> unrecorded_;

  // Submissions waiting for the committer.
  struct PendingSubmit {
    JobRecord record;
    SubmitDone done;
  };
  std::mutex submit_mu_;  // guards pending_, committer_stopping_; never held across the store
  std::condition_variable submit_cv_;
  std::deque<PendingSubmit> pending_;
  bool committer_stopping_ = false;  // set by Shutdown(): drain, then exit
  std::thread committer_;
};

}  // namespace hxdem::server
