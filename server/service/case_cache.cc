#include "server/service/case_cache.h"

#include <utility>

#include "server/service/job_proto.h"

namespace hxdem::server {

ParsedCaseCache::ParsedCaseCache(size_t max_json_bytes) : max_json_bytes_(max_json_bytes) {}

std::shared_ptr<const v1::Case> ParsedCaseCache::Get(const std::string& id, const std::string& case_json) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = entries_.find(id);
    if (it != entries_.end()) {
      if (it->second.json == case_json) {
        recent_.splice(recent_.begin(), recent_, it->second.recent);
        return it->second.parsed;
      }
      json_bytes_ -= it->second.json.size();
      recent_.erase(it->second.recent);
      entries_.erase(it);
    }
  }
  // Parsed outside the lock: concurrent GetJobs of other jobs do not wait.
  auto parsed = std::make_shared<v1::Case>();
  if (!MessageFromStoreJson(case_json, parsed.get())) return nullptr;
  if (case_json.size() > max_json_bytes_) return parsed;
  std::lock_guard<std::mutex> lock(mu_);
  if (entries_.count(id) > 0) return parsed;  // another call put it there meanwhile
  while (!recent_.empty() && json_bytes_ + case_json.size() > max_json_bytes_) {
    auto last = entries_.find(recent_.back());
    json_bytes_ -= last->second.json.size();
    entries_.erase(last);
    recent_.pop_back();
  }
  recent_.push_front(id);
  entries_.emplace(id, Entry{case_json, parsed, recent_.begin()});
  json_bytes_ += case_json.size();
  return parsed;
}

size_t ParsedCaseCache::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_.size();
}

size_t ParsedCaseCache::json_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return json_bytes_;
}

}  // namespace hxdem::server
