// The parsed cases of recent GetJob calls. A job's stored case JSON never
// changes, but parsing it is most of a GetJob: protobuf's JSON parser takes
// about 120 us for the paper case's 3.3 kB and 2.8 ms for a 110 kB case of
// 100 tubes and 200 regions, where the store's read of the whole row takes 5
// and 42 us. So GetJob parses a job's case once and copies it from here.
#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "hxdem/v1/case.pb.h"

namespace hxdem::server {

class ParsedCaseCache {
 public:
  // Keeps the most recently used cases while their JSON adds up to at most
  // `max_json_bytes`; a case larger than that alone is parsed every time.
  explicit ParsedCaseCache(size_t max_json_bytes);

  // The Case that `case_json` (job `id`'s stored case) parses to, parsed on
  // the first call; a hit needs the same id and byte for byte the same JSON,
  // so a changed or reused id can never return a stale case. nullptr if the
  // JSON does not parse (nothing is kept then). Thread-safe.
  std::shared_ptr<const v1::Case> Get(const std::string& id, const std::string& case_json);

  size_t size() const;        // cases kept
  size_t json_bytes() const;  // their JSON's bytes

 private:
  struct Entry {
    std::string json;
    std::shared_ptr<const v1::Case> parsed;
    std::list<std::string>::iterator recent;  // its place in recent_
  };

  const size_t max_json_bytes_;
  mutable std::mutex mu_;  // guards the rest
  std::unordered_map<std::string, Entry> entries_;
  std::list<std::string> recent_;  // ids, most recently used first
  size_t json_bytes_ = 0;
};

}  // namespace hxdem::server
