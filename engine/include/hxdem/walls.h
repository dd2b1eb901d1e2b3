// Walls: finite planes, cylinders with axis along y (immersed tubes), and a
// plane moving with a prescribed velocity (the discharge baffle).
//
// Each wall has the particle-wall material pair of its material and keeps its
// own contact history with each particle (in the simulation, keyed by particle
// id and wall index). For wall contacts R* = R of the particle and m* = m.
#pragma once

#include <string>

#include "hxdem/vec.h"

namespace hxdem {

enum class WallKind { kPlane, kCylinderY };

struct Wall {
  WallKind kind = WallKind::kPlane;
  std::string name;
  int32_t material = 1;  // index into the MaterialTable (default: steel)

  // kPlane: a point on the plane and the unit normal pointing into the domain.
  // A particle touches the plane only while its centre projects inside the
  // axis-aligned box [lo, hi] (the finite extent); use +-inf for unbounded.
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  Vec3 lo = Vec3::Constant(-1e300);
  Vec3 hi = Vec3::Constant(1e300);
  // Prescribed translation velocity [m/s] (the baffle); the plane moves with it.
  Vec3 velocity = Vec3::Zero();

  // kCylinderY: axis parallel to y through (center.x, center.z); particles are
  // outside. `radius` in metres.
  Vec3 center = Vec3::Zero();
  double radius = 0.0;

  static Wall Plane(std::string name, const Vec3& point, const Vec3& normal, int32_t material = 1);
  static Wall CylinderY(std::string name, double cx, double cz, double r, int32_t material = 1);
};

// Axis-aligned periodic domain. Only axes with periodic[a] set wrap; positions
// along them are kept in [lo[a], hi[a]) at every neighbour-list rebuild.
struct PeriodicBox {
  bool periodic[3] = {false, false, false};
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
};

}  // namespace hxdem
