// Rolling resistance models. Internal header (inline, used in the pair loop).
#pragma once

#include <cmath>

#include "hxdem/vec.h"

namespace hxdem::internal {

// Constant directional torque, the paper's eq. (6) in EDEM's standard form
// (type A): each contact resists rolling with mu_r |F_n| r_c (r_c: the
// sphere's centre-to-contact distance) along -w/|w|, w the sphere's OWN
// angular velocity. All contacts of a sphere push along the same direction,
// so they are summed first: `roll_max` = sum over contacts of mu_r |F_n| r_c.
// (LIGGGHTS's "cdt" instead uses each pair's relative angular velocity and
// only the elastic part of F_n.)
//
// Stick limit: applied literally, the constant torque overshoots when w is
// small and flips w every step, so a sphere that should rest creeps. Here the
// torque that would stop the spin at the end of this step, given the other
// torques `t_other`, is applied when it is within roll_max (the sphere stops
// rolling, as static rolling resistance does); otherwise roll_max acts against
// that trial direction, which is -w/|w| whenever the sphere is rolling.
// Velocity Verlet: the end-of-step spin is w_half + (t_other + tau) inv_I dt/2.
inline Vec3 ConstantTorque(double roll_max, const Vec3& t_other, const Vec3& w_half, double inv_inertia,
                           double dt) {
  const Vec3 trial = w_half * (2.0 / (inv_inertia * dt)) + t_other;
  const double n2 = trial.squaredNorm();
  if (n2 <= roll_max * roll_max) return -trial;
  return (-roll_max / std::sqrt(n2)) * trial;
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
