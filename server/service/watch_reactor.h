// WatchReactor: one WatchJob stream (callback API, one write in flight).
//
// The reactor is a JobWatcher: the job's JobChannel pushes events into it from
// the worker thread; it queues Job events (never dropped) and keeps only the
// newest Progress (a slow client skips reports instead of buffering them),
// and writes one message at a time. It ends the stream after the terminal Job
// (OK), on OnClose (the server is stopping), or when the client goes away
// (OnCancel / a failed write). It deletes itself in OnDone, after
// unsubscribing, so a disconnected watcher costs nothing.
#pragma once

#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

#include "hxdem/v1/service.pb.h"
#include "server/service/job_channel.h"

namespace hxdem::server {

class WatchReactor final : public grpc::ServerWriteReactor<v1::JobEvent>, public JobWatcher {
 public:
  // `unsubscribe` is called once, from OnDone, before the reactor is deleted;
  // it must detach this watcher from its channel (a no-op if it never was
  // subscribed).
  explicit WatchReactor(std::function<void(JobWatcher*)> unsubscribe);

  // Ends the stream with `status` before any event (e.g. NOT_FOUND).
  void FinishWithError(const grpc::Status& status);

  // JobWatcher (called from the channel, with its lock held).
  void OnEvent(const v1::JobEvent& event) override;
  void OnClose(const grpc::Status& status) override;

  // grpc::ServerWriteReactor.
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  // What to do after releasing mu_: start a write of out_, finish, or nothing.
  enum class Action { kNone, kWrite, kFinish };
  // Picks the next step. REQUIRES: mu_ held.
  Action NextLocked();
  void Act(Action action);

  std::function<void(JobWatcher*)> unsubscribe_;
  std::mutex mu_;
  std::deque<v1::JobEvent> jobs_;            // pending Job events, in order
  std::optional<v1::JobEvent> progress_;     // newest pending Progress
  bool terminal_queued_ = false;             // the terminal Job is in jobs_ (or sent)
  bool terminal_sent_ = false;
  bool write_in_flight_ = false;
  bool finished_ = false;                    // Finish() was called (or is about to be)
  std::optional<grpc::Status> finish_status_;  // finish with this once idle
  v1::JobEvent out_;                         // the message being written
};

}  // namespace hxdem::server
