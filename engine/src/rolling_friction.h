// Rolling resistance models. Internal header (inline, used in the pair loop).
//
// Three constant-torque variants (RollingModel in hxdem/contact_options.h) and
// the elastic-plastic spring-dashpot. Notation: w_i the angular velocity of
// sphere i at the half step (velocity Verlet evaluates every force with the
// half-step velocities), r_c its centre-to-contact distance, F_n the normal
// force, n the unit contact normal, R* = R_i R_j / (R_i + R_j).
//
//  kConstantTorqueLiteral: EDEM's "standard rolling friction" (type A of Ai,
//    Chen, Rotter, Ooi 2011, Powder Technol. 206, 269, eq. 14; the paper's
//    eq. 6), applied literally:
//      tau_i = -mu_r |F_n| r_c w_i / |w_i|   per contact, on sphere i only.
//    All of a sphere's contacts push along the same -w_i/|w_i|, so their
//    magnitudes are summed first (`roll_max` = sum mu_r |F_n| r_c). With no
//    stick a sphere that should rest chatters: the full torque flips w_i every
//    step (LiteralConstantTorque).
//  kConstantTorque (default): the same torque with a stick limit, below.
//  kCdt: LIGGGHTS 3.8's "rolling_friction cdt" (constant directional torque;
//    LIGGGHTS documentation, gran rolling_friction cdt; Zhou et al. 1999,
//    Physica A 269, 536): per contact, from the pair's RELATIVE angular
//    velocity w_r = w_i - w_j (a wall does not rotate: w_r = w_i),
//      t = mu_r F_n,el R_c w_r / |w_r|,  t -= (t . n) n  (torsion removed),
//      tau_i = -t,  tau_j = +t,
//    with F_n,el = (2/3) S_n delta the ELASTIC Hertz force (no damping) and
//    R_c = R* for a pair, R_i - delta/2 for a wall. No stick (Cdt).
//
// The stick limit (kConstantTorque). Velocity Verlet applies a step's torque
// tau twice: in this step's second half kick and in the next step's first.
// With t_other the sphere's other torques, the next half-step spin is
//   w_half' = w_half + (t_other + tau) inv_I dt.
// The torque that makes it zero is tau* = -(w_half / (inv_I dt) + t_other).
// When |tau*| <= roll_max the sphere sticks: tau* is applied, the half-step
// spin (the one the contact law sees) is zero from the next step on, and the
// end-of-step spin is w_half / 2 for this one step and zero after. Otherwise
// roll_max acts against trial = -tau*, which is along w whenever the sphere
// rolls. (An earlier version zeroed the END-of-step spin instead, tau =
// -(2 w_half / (inv_I dt) + t_other); then w_half' = -w_half: the spin seen by
// the contacts flipped sign every step while the reported spin read zero.)
#pragma once

#include <cmath>

#include "hxdem/vec.h"

namespace hxdem::internal {

// kConstantTorque: the stopping torque when it is within roll_max, else
// roll_max against the trial direction (see the stick limit above). Returns
// the rolling torque on this sphere.
inline Vec3 ConstantTorque(double roll_max, const Vec3& t_other, const Vec3& w_half, double inv_inertia,
                           double dt) {
  const Vec3 trial = w_half * (1.0 / (inv_inertia * dt)) + t_other;
  const double n2 = trial.squaredNorm();
  if (n2 <= roll_max * roll_max) return -trial;
  return (-roll_max / std::sqrt(n2)) * trial;
}

// kConstantTorqueLiteral: -roll_max w/|w|; zero for a sphere that does not spin.
inline Vec3 LiteralConstantTorque(double roll_max, const Vec3& w_half) {
  const double n2 = w_half.squaredNorm();
  if (!(n2 > 0.0)) return Vec3::Zero();
  return (-roll_max / std::sqrt(n2)) * w_half;
}

// kCdt: the torque t of the header (the first sphere gets -t, its partner +t).
// `fn_elastic` >= 0 [N], `r_c` = R* (pair) or R_i - delta/2 (wall) [m].
inline Vec3 Cdt(double mu_r, double fn_elastic, double r_c, const Vec3& n, const Vec3& w_rel) {
  const double n2 = w_rel.squaredNorm();
  if (!(n2 > 0.0)) return Vec3::Zero();
  Vec3 t = (mu_r * fn_elastic * r_c / std::sqrt(n2)) * w_rel;
  t -= t.dot(n) * n;
  return t;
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
