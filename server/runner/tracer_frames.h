// The tracer-layer snapshots as one dense [frame][tracer] table, the shape
// H5MD and XDMF want. The engine reports each snapshot with its own id list
// (a tracer that has left the exchanger may be missing from later ones).
#pragma once

#include <cstdint>
#include <vector>

#include "hxdem/study.h"

namespace hxdem::server {

struct TracerFrames {
  std::vector<int64_t> ids;     // every tracer seen in any snapshot, first-seen order
  std::vector<double> times;    // physical time of each frame [s]
  // positions[(frame * ids.size() + tracer) * 3 + axis] [m]. A tracer absent
  // from a snapshot (it had left) is NaN there, not its last position: a
  // reader can tell "gone" from "standing still", and ParaView draws nothing
  // for a NaN point.
  std::vector<double> positions;
  size_t frames() const { return times.size(); }
};

TracerFrames BuildTracerFrames(const std::vector<PatternSnapshot>& snapshots);

// Flattens [n][3] vectors to 3n doubles (row-major), for HDF5.
std::vector<double> Flatten(const std::vector<Vec3>& v);

}  // namespace hxdem::server
