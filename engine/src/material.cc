#include "hxdem/material.h"

#include <cmath>
#include <string>

#include "hxdem/common/bed_formulas.h"

namespace hxdem {

int MaterialTable::Add(Material m) {
  materials_.push_back(std::move(m));
  return static_cast<int>(materials_.size()) - 1;
}

void MaterialTable::SetPair(int a, int b, const PairProperties& p) {
  pairs_[a * kMax + b] = p;
  pairs_[b * kMax + a] = p;
}

Status MaterialTable::Validate() const {
  if (materials_.empty()) return Status::InvalidArgument("materials: none defined; add at least one");
  if (size() > kMax) {
    return Status::InvalidArgument("materials: " + std::to_string(size()) + " defined, at most " +
                                   std::to_string(kMax) + " are supported");
  }
  for (int i = 0; i < size(); ++i) {
    const Material& m = materials_[i];
    const std::string where = "materials[" + std::to_string(i) + "] (" + m.name + ")";
    if (!(m.density > 0)) return Status::InvalidArgument(where + ": density must be > 0 kg/m^3");
    if (!(m.shear_modulus > 0)) return Status::InvalidArgument(where + ": shear modulus must be > 0 Pa");
    if (!(m.poisson > -1.0 && m.poisson < 0.5)) {
      return Status::InvalidArgument(where + ": Poisson ratio must lie in (-1, 0.5)");
    }
    for (int j = i; j < size(); ++j) {
      const PairProperties& p = pair(i, j);
      const std::string pw = "pair(" + std::to_string(i) + "," + std::to_string(j) + ")";
      if (!(p.restitution > 0.0 && p.restitution <= 1.0)) {
        return Status::InvalidArgument(pw + ": restitution must lie in (0, 1]");
      }
      if (!(p.friction >= 0.0)) return Status::InvalidArgument(pw + ": friction must be >= 0");
      if (!(p.rolling_friction >= 0.0)) {
        return Status::InvalidArgument(pw + ": rolling friction must be >= 0");
      }
    }
  }
  return Status::Ok();
}

MaterialTable MaterialTable::PaperDefaults() {
  // Guo et al., Table 1.
  MaterialTable t;
  const int coke = t.Add({"semi-coke", 1000.0, 1e8, 0.3});
  const int steel = t.Add({"steel", 7800.0, 7e10, 0.3});
  t.SetPair(coke, coke, {0.6, 0.05, 0.5});
  t.SetPair(coke, steel, {0.4, 0.05, 0.5});
  // steel-steel keeps the table's default: walls never touch walls.
  return t;
}

PairCoefficients ComputePairCoefficients(const Material& a, const Material& b,
                                         const PairProperties& p) {
  const double ea = a.YoungsModulus(), eb = b.YoungsModulus();
  PairCoefficients c;
  c.e_star = 1.0 / ((1.0 - a.poisson * a.poisson) / ea + (1.0 - b.poisson * b.poisson) / eb);
  c.g_star = 1.0 / (2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / ea +
                    2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / eb);
  const double ln_e = std::log(p.restitution);
  c.beta = ln_e / std::sqrt(ln_e * ln_e + M_PI * M_PI);
  c.friction = p.friction;
  c.rolling = p.rolling_friction;
  c.restitution = p.restitution;
  return c;
}

double RayleighTime(const Material& m, double radius) {
  return bed::RayleighTime(radius, m.density, m.shear_modulus, m.poisson);
}

}  // namespace hxdem
