// JobChannel: the in-memory fan-out of one job's events to its watchers.
//
// The worker running a job publishes progress and state changes here; every
// WatchJob stream of that job is a JobWatcher subscribed to the channel. The
// channel keeps the latest Job and Progress so a new watcher starts from the
// current state, and throttles progress to one event per `min_interval`
// (the engine reports ~5/s; watchers get at most ~4/s), except that the first
// report of a new phase always goes out: a watcher sees every phase, however
// short (a tiny case's discharge can take less than min_interval).
//
// Thread safety: all methods may be called from any thread. Watcher callbacks
// run with the channel's lock held, so they must not block and must not call
// back into the channel (lock order: JobManager registry -> channel ->
// watcher).
#pragma once

#include <chrono>
#include <mutex>
#include <optional>
#include <vector>

#include <grpcpp/support/status.h>

#include "hxdem/v1/service.pb.h"

namespace hxdem::server {

class JobWatcher {
 public:
  virtual ~JobWatcher() = default;
  // A Job (first, on state changes, terminal last) or a Progress event. After
  // a terminal Job the watcher is unsubscribed and receives nothing more.
  virtual void OnEvent(const v1::JobEvent& event) = 0;
  // The server is shutting down: end the stream with `status`. The watcher
  // is unsubscribed and receives nothing more.
  virtual void OnClose(const grpc::Status& status) = 0;
};

// True for a Job event whose state is SUCCEEDED, FAILED or CANCELLED.
bool IsTerminalEvent(const v1::JobEvent& event);

class JobChannel {
 public:
  JobChannel(v1::Job initial, std::chrono::milliseconds min_interval);

  // Adds `watcher` and at once sends it the current Job (with the latest
  // progress in Job.progress). On a finished or closed channel the watcher
  // gets the terminal Job or OnClose instead and is not kept.
  // REQUIRES: `watcher` stays alive until Unsubscribe or its terminal event.
  void Subscribe(JobWatcher* watcher);
  // Removes `watcher`; afterwards no callback of this channel touches it.
  void Unsubscribe(JobWatcher* watcher);

  // A new state of the job. A terminal state is delivered to every watcher,
  // who are then dropped; later publishes are ignored.
  void PublishJob(const v1::Job& job);
  // A progress report; dropped if the previous one went out less than
  // min_interval ago and was of the same phase (the latest is still kept for
  // new watchers and GetJob).
  void PublishProgress(const v1::Progress& progress);
  // Ends every watcher's stream with `status` (server shutdown).
  void Close(const grpc::Status& status);

  std::optional<v1::Progress> LatestProgress() const;
  size_t WatcherCount() const;

 private:
  mutable std::mutex mu_;
  v1::Job job_;                            // latest state
  std::optional<v1::Progress> progress_;   // latest report
  std::chrono::milliseconds min_interval_;
  std::chrono::steady_clock::time_point last_progress_sent_{};
  v1::Phase last_phase_sent_ = v1::PHASE_UNSPECIFIED;
  bool finished_ = false;                  // a terminal Job was published
  std::optional<grpc::Status> closed_;     // Close() was called
  std::vector<JobWatcher*> watchers_;      // not owned
};

}  // namespace hxdem::server
