// Pieces of the validator shared between its files; not part of the API.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hxdem/case/case_file.h"
#include "hxdem/v1/case.pb.h"

namespace hxdem::casefile {

// Collects violations in the order found.
class ViolationList {
 public:
  void Add(std::string field, std::string description) {
    items_.push_back({std::move(field), std::move(description)});
  }
  std::vector<Violation> Take() { return std::move(items_); }

 private:
  std::vector<Violation> items_;
};

// A number for a message: up to 6 significant digits, and "3.0" rather than
// "3" so that a reader sees a length, e.g. "x=3.0 m".
std::string Num(double v);
// A count with thousands separators: 2400000 -> "2,400,000".
std::string Count(int64_t n);

// The most entries any list of a case may have (tubes, areas, bins, pattern
// times, planes, ...), and the most tracked trajectories.
inline constexpr int kMaxListLength = 1000;

// Every double in the message tree that is NaN or infinite (JSON accepts
// "NaN" and "Infinity" for doubles), every enum number without a name, and
// every list longer than kMaxListLength. `prefix` is the path of `m`.
void CheckFinite(const google::protobuf::Message& m, const std::string& prefix, ViolationList* out);
// Whether any list in the message tree is longer than kMaxListLength.
bool HasOverlongList(const google::protobuf::Message& m);

// Exchanger, tubes, baffle and tracer band. REQUIRES: d has defaults applied.
void CheckGeometry(const hxdem::v1::Case& d, ViolationList* out);

}  // namespace hxdem::casefile
