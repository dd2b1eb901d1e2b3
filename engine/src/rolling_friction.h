// Rolling resistance models. Internal header (inline, used in the pair loop).
#pragma once

#include <cmath>

#include "hxdem/vec.h"

namespace hxdem::internal {

// Constant directional torque, the paper's eq. (6) in EDEM's standard form
// (type A): tau_i = -mu_r |F_n| r_c w_i / |w_i|, with r_c this sphere's
// centre-to-contact distance and w_i its OWN angular velocity. (LIGGGHTS's
// "cdt" uses the pair's relative angular velocity and only the elastic part of
// F_n; for a sphere on a fixed wall the two agree up to damping.)
inline Vec3 ConstantTorque(double mu_r, double fn_abs, double r_c, const Vec3& w) {
  const double w2 = w.squaredNorm();
  if (w2 == 0.0) return Vec3::Zero();
  return (-mu_r * fn_abs * r_c / std::sqrt(w2)) * w;
}

// Elastic-plastic spring-dashpot (Ai, Chen, Rotter, Ooi 2011, model C).
// k_r = 2.25 k_n mu_r^2 R*^2 with k_n the Hertz normal stiffness S_n; the
// spring torque m (on this particle, history) is incremented by -k_r dtheta
// with dtheta the rolling part of the relative rotation (twist excluded),
// capped at mu_r R* |F_n|; viscous damping -eta 2 sqrt(I_r k_r) w_r acts only
// while the spring is not fully mobilised. Returns the torque on this particle;
// the partner gets the negative.
inline Vec3 Epsd(double mu_r, double fn_abs, double sn, double r_eff, double inertia_eff,
                 double damping_ratio, const Vec3& n, const Vec3& w_rel, double dt, Vec3& m) {
  const Vec3 w_roll = w_rel - w_rel.dot(n) * n;
  const double kr = 2.25 * sn * mu_r * mu_r * r_eff * r_eff;
  // Keep the stored torque in the tangent plane.
  m -= m.dot(n) * n;
  m -= kr * dt * w_roll;
  const double mmax = mu_r * r_eff * fn_abs;
  const double m2 = m.squaredNorm();
  if (m2 > mmax * mmax) {
    m *= mmax / std::sqrt(m2);
    return m;
  }
  return m - damping_ratio * 2.0 * std::sqrt(inertia_eff * kr) * w_roll;
}

}  // namespace hxdem::internal
