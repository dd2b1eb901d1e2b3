// Basic vector type used throughout the engine (metres, m/s, N, ...: SI).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hxdem {
using Vec3 = Eigen::Vector3d;
}  // namespace hxdem
