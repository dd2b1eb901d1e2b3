#include "server/runner/tracer_frames.h"

#include <algorithm>
#include <limits>
#include <unordered_map>

namespace hxdem::server {

TracerFrames BuildTracerFrames(const std::vector<PatternSnapshot>& snapshots) {
  TracerFrames out;
  std::unordered_map<int64_t, size_t> column;
  for (const PatternSnapshot& s : snapshots) {
    for (int64_t id : s.ids) {
      if (column.emplace(id, out.ids.size()).second) out.ids.push_back(id);
    }
  }
  const size_t n = out.ids.size();
  out.positions.assign(snapshots.size() * n * 3, std::numeric_limits<double>::quiet_NaN());
  for (size_t f = 0; f < snapshots.size(); ++f) {
    const PatternSnapshot& s = snapshots[f];
    out.times.push_back(s.physical_time);
    // Ids and positions are parallel; a malformed snapshot with fewer
    // positions than ids only fills what it has.
    const size_t m = std::min(s.ids.size(), s.positions.size());
    for (size_t j = 0; j < m; ++j) {
      const size_t base = (f * n + column[s.ids[j]]) * 3;
      for (int a = 0; a < 3; ++a) out.positions[base + a] = s.positions[j][a];
    }
  }
  return out;
}

std::vector<double> Flatten(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(v.size() * 3);
  for (const Vec3& p : v) {
    out.push_back(p.x());
    out.push_back(p.y());
    out.push_back(p.z());
  }
  return out;
}

}  // namespace hxdem::server
