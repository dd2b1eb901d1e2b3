#include "hxdem/walls.h"

namespace hxdem {

Wall Wall::Plane(std::string name, const Vec3& point, const Vec3& normal, int32_t material) {
  Wall w;
  w.kind = WallKind::kPlane;
  w.name = std::move(name);
  w.point = point;
  w.normal = normal.normalized();
  w.material = material;
  return w;
}

Wall Wall::CylinderY(std::string name, double cx, double cz, double r, int32_t material) {
  Wall w;
  w.kind = WallKind::kCylinderY;
  w.name = std::move(name);
  w.center = Vec3(cx, 0.0, cz);
  w.radius = r;
  w.material = material;
  return w;
}

}  // namespace hxdem
