#include "hxdem/particles.h"

#include <cmath>

namespace hxdem {

void ParticleStore::Add(int64_t pid, const Vec3& pos, double r, double density, int32_t mat) {
  const double mass = density * 4.0 / 3.0 * M_PI * r * r * r;
  x.push_back(pos);
  v.push_back(Vec3::Zero());
  w.push_back(Vec3::Zero());
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  radius.push_back(r);
  inv_mass.push_back(1.0 / mass);
  inv_inertia.push_back(1.0 / (0.4 * mass * r * r));
  id.push_back(pid);
  material.push_back(mat);
  tags.push_back(kTagNone);
}

void ParticleStore::Clear() { *this = ParticleStore(); }

namespace {
template <typename T>
void PermuteArray(std::vector<T>& a, const std::vector<int32_t>& order) {
  std::vector<T> out(a.size());
  for (size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}
}  // namespace

void ParticleStore::Permute(const std::vector<int32_t>& order) {
  PermuteArray(x, order);
  PermuteArray(v, order);
  PermuteArray(w, order);
  PermuteArray(f, order);
  PermuteArray(t, order);
  PermuteArray(radius, order);
  PermuteArray(inv_mass, order);
  PermuteArray(inv_inertia, order);
  PermuteArray(id, order);
  PermuteArray(material, order);
  PermuteArray(tags, order);
}

}  // namespace hxdem
