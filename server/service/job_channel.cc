#include "server/service/job_channel.h"

#include <algorithm>
#include <utility>

namespace hxdem::server {

bool IsTerminalEvent(const v1::JobEvent& event) {
  if (!event.has_job()) return false;
  const v1::JobState s = event.job().state();
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED || s == v1::JOB_STATE_CANCELLED;
}

JobChannel::JobChannel(v1::Job initial, std::chrono::milliseconds min_interval)
    : job_(std::move(initial)), min_interval_(min_interval) {
  if (job_.has_progress()) progress_ = job_.progress();
}

void JobChannel::Subscribe(JobWatcher* watcher) {
  std::lock_guard<std::mutex> lock(mu_);
  if (closed_) {
    watcher->OnClose(*closed_);
    return;
  }
  v1::JobEvent event;
  *event.mutable_job() = job_;
  if (progress_) *event.mutable_job()->mutable_progress() = *progress_;
  watcher->OnEvent(event);
  if (!finished_) watchers_.push_back(watcher);
}

void JobChannel::Unsubscribe(JobWatcher* watcher) {
  std::lock_guard<std::mutex> lock(mu_);
  watchers_.erase(std::remove(watchers_.begin(), watchers_.end(), watcher), watchers_.end());
}

void JobChannel::PublishJob(const v1::Job& job) {
  std::lock_guard<std::mutex> lock(mu_);
  if (finished_ || closed_) return;
  job_ = job;
  if (job_.has_progress()) progress_ = job_.progress();
  v1::JobEvent event;
  *event.mutable_job() = job_;
  for (JobWatcher* w : watchers_) w->OnEvent(event);
  if (IsTerminalEvent(event)) {
    finished_ = true;
    watchers_.clear();
  }
}

void JobChannel::PublishProgress(const v1::Progress& progress) {
  std::lock_guard<std::mutex> lock(mu_);
  if (finished_ || closed_) return;
  progress_ = progress;
  const auto now = std::chrono::steady_clock::now();
  if (progress.phase() == last_phase_sent_ && now - last_progress_sent_ < min_interval_) return;
  last_progress_sent_ = now;
  last_phase_sent_ = progress.phase();
  v1::JobEvent event;
  *event.mutable_progress() = progress;
  for (JobWatcher* w : watchers_) w->OnEvent(event);
}

void JobChannel::Close(const grpc::Status& status) {
  std::lock_guard<std::mutex> lock(mu_);
  if (closed_) return;
  closed_ = status;
  for (JobWatcher* w : watchers_) w->OnClose(status);
  watchers_.clear();
}

std::optional<v1::Progress> JobChannel::LatestProgress() const {
  std::lock_guard<std::mutex> lock(mu_);
  return progress_;
}

size_t JobChannel::WatcherCount() const {
  std::lock_guard<std::mutex> lock(mu_);
  return watchers_.size();
}

}  // namespace hxdem::server
