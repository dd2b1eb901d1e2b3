#include "server/service/watch_reactor.h"

#include <utility>

namespace hxdem::server {

WatchReactor::WatchReactor(std::function<void(JobWatcher*)> unsubscribe)
    : unsubscribe_(std::move(unsubscribe)) {}

void WatchReactor::FinishWithError(const grpc::Status& status) {
  Action action;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!finish_status_) finish_status_ = status;
    action = NextLocked();
  }
  Act(action);
}

void WatchReactor::OnEvent(const v1::JobEvent& event) {
  Action action;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_ || terminal_queued_) return;
    if (event.has_job()) {
      jobs_.push_back(event);
      if (IsTerminalEvent(event)) {
        terminal_queued_ = true;
        progress_.reset();  // stale once the job is over
      }
    } else {
      progress_ = event;
    }
    action = NextLocked();
  }
  Act(action);
}

void WatchReactor::OnClose(const grpc::Status& status) {
  Action action;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!finish_status_) finish_status_ = status;
    jobs_.clear();
    progress_.reset();
    action = NextLocked();
  }
  Act(action);
}

void WatchReactor::OnWriteDone(bool ok) {
  Action action;
  {
    std::lock_guard<std::mutex> lock(mu_);
    write_in_flight_ = false;
    if (!ok && !finish_status_) {
      // The client is gone: nothing more can be delivered.
      finish_status_ = grpc::Status(grpc::StatusCode::CANCELLED, "watcher disconnected");
    }
    action = NextLocked();
  }
  Act(action);
}

void WatchReactor::OnCancel() {
  Action action;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!finish_status_) {
      finish_status_ = grpc::Status(grpc::StatusCode::CANCELLED, "watch cancelled by the client");
    }
    action = NextLocked();
  }
  Act(action);
}

void WatchReactor::OnDone() {
  unsubscribe_(this);
  delete this;
}

WatchReactor::Action WatchReactor::NextLocked() {
  if (finished_ || write_in_flight_) return Action::kNone;
  if (finish_status_) {
    finished_ = true;
    return Action::kFinish;
  }
  if (terminal_sent_) {
    finished_ = true;
    finish_status_ = grpc::Status::OK;
    return Action::kFinish;
  }
  if (!jobs_.empty()) {
    out_ = std::move(jobs_.front());
    jobs_.pop_front();
    terminal_sent_ = IsTerminalEvent(out_);
  } else if (progress_) {
    out_ = std::move(*progress_);
    progress_.reset();
  } else {
    return Action::kNone;
  }
  write_in_flight_ = true;
  return Action::kWrite;
}

void WatchReactor::Act(Action action) {
  // Outside mu_: out_ and finish_status_ are not touched by anyone else while
  // a write is in flight or once finished_ is set.
  switch (action) {
    case Action::kNone:
      break;
    case Action::kWrite:
      StartWrite(&out_);
      break;
    case Action::kFinish:
      Finish(*finish_status_);
      break;
  }
}

}  // namespace hxdem::server
