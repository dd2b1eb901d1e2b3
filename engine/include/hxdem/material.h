// Materials, material pairs and the contact coefficients derived from them.
//
// Units: density kg/m^3, shear modulus Pa, Poisson ratio dimensionless.
// The defaults are the paper's Table 1 (Guo et al.): semi-coke particles and
// steel walls/tubes.
#pragma once

#include <string>
#include <vector>

#include "hxdem/common/status.h"

namespace hxdem {

struct Material {
  std::string name;
  double density = 0.0;        // kg/m^3
  double shear_modulus = 0.0;  // Pa
  double poisson = 0.0;        // [-]
  double YoungsModulus() const { return 2.0 * shear_modulus * (1.0 + poisson); }
  bool operator==(const Material&) const = default;
};

// Interaction properties of a pair of materials (symmetric).
struct PairProperties {
  double friction = 0.0;          // static (Coulomb) friction coefficient mu_s [-]
  double rolling_friction = 0.0;  // rolling friction coefficient mu_r [-]
  double restitution = 0.5;       // normal coefficient of restitution e, in (0, 1]
  bool operator==(const PairProperties&) const = default;
};

// Material list plus a symmetric pair table. Index 0.. into `materials`.
class MaterialTable {
 public:
  int Add(Material m);  // returns the new index
  void SetPair(int a, int b, const PairProperties& p);
  int size() const { return static_cast<int>(materials_.size()); }
  const Material& material(int i) const { return materials_[i]; }
  const PairProperties& pair(int a, int b) const { return pairs_[a * kMax + b]; }
  Status Validate() const;
  bool operator==(const MaterialTable&) const = default;

  // Paper Table 1: material 0 = semi-coke, 1 = steel.
  static MaterialTable PaperDefaults();
  static constexpr int kMax = 8;

 private:
  std::vector<Material> materials_;
  std::vector<PairProperties> pairs_ = std::vector<PairProperties>(kMax * kMax);
};

// Coefficients of one contact type (material pair), computed once.
// EDEM/LIGGGHTS forms:
//   1/E* = (1-v1^2)/E1 + (1-v2^2)/E2
//   1/G* = 2(2-v1)(1+v1)/E1 + 2(2-v2)(1+v2)/E2
//   beta = ln e / sqrt(ln^2 e + pi^2)
struct PairCoefficients {
  double e_star = 0.0;    // effective Young's modulus E* [Pa]
  double g_star = 0.0;    // effective shear modulus G* [Pa]
  double beta = 0.0;      // damping ratio coefficient [-] (negative for e < 1)
  double friction = 0.0;  // mu_s
  double rolling = 0.0;   // mu_r
  double restitution = 1.0;
};

PairCoefficients ComputePairCoefficients(const Material& a, const Material& b,
                                         const PairProperties& p);

// Rayleigh time step for a particle of radius r [m] of material m:
//   t_R = pi r sqrt(rho/G) / (0.1631 v + 0.8766)  (hxdem/common/bed_formulas.h)
double RayleighTime(const Material& m, double radius);

}  // namespace hxdem
