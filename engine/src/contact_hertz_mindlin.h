// Hertz-Mindlin (no slip) contact law, the paper's eqs. (2)-(5), in the
// EDEM/LIGGGHTS form. Internal header: inline so the pair loop can inline it.
//
// Inputs are explicit: contact geometry (unit normal n pointing from the
// partner to this particle, overlap delta), the relative velocity of this
// particle's contact point w.r.t. the partner's, effective radius R* and mass
// m*, the pair coefficients, the tangential spring history and dt.
//
//   S_n = 2 E* sqrt(R* delta)            normal stiffness [N/m]
//   S_t = 8 G* sqrt(R* delta)            tangential stiffness [N/m]
//   F_n = 4/3 E* sqrt(R*) delta^{3/2}    = (2/3) S_n delta        eq. (2)
//   F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n                    eq. (3)
//   F_t = -S_t xi, |F_t| <= mu_s |F_n|                           eq. (4)
//   F_t^d = -2 sqrt(5/6) beta sqrt(S_t m*) v_t                    eq. (5)
// with beta = ln e / sqrt(ln^2 e + pi^2) < 0, so the damping coefficients
// gamma = -2 sqrt(5/6) beta sqrt(S m*) are positive and F^d = -gamma v.
//
// The tangential spring xi is rotated into the current tangent plane every
// step (projection, keeping its length: a contact that rolls over keeps its
// stored force), incremented by v_t dt, and when the total tangential force
// exceeds mu_s |F_n| the force is capped and xi reset so that the spring plus
// damping equals the capped value (Coulomb sliding, as LIGGGHTS does).
//
// Restitution: with the attractive tail (F_n may become slightly negative as
// the spheres separate) this damping gives exactly the input e; clipping
// F_n >= 0 ends the contact earlier and gives a larger e (0.5 -> ~0.55).
#pragma once

#include <cmath>

#include "hxdem/contact_options.h"
#include "hxdem/vec.h"

namespace hxdem::internal {

// Per pair type, precomputed.
struct ContactCoeffs {
  double e_star = 0;   // [Pa]
  double g_star = 0;   // [Pa]
  double damp = 0;     // -2 sqrt(5/6) beta >= 0
  double friction = 0; // mu_s
  double rolling = 0;  // mu_r
};

// One side's share of a pair's result, as the gather sums it: the force on
// the owner (the partner subtracts it), the torque on this side, and the
// constant-torque rolling magnitude mu_r |F_n| r_c for this side [N m] (its
// direction, the sphere's own spin, is applied per sphere in the gather).
struct PairSide {
  Vec3 force = Vec3::Zero();   // [N]
  Vec3 torque = Vec3::Zero();  // [N m]
  double roll = 0.0;           // [N m]
};

struct NormalTangentialForce {
  Vec3 force;       // on this particle [N]
  double fn = 0;    // signed normal force (positive = repulsive) [N]
  double sn = 0;    // normal stiffness S_n [N/m] (for the EPSD rolling spring)
};

[[gnu::always_inline]] inline NormalTangentialForce HertzMindlin(const Vec3& n, double delta, const Vec3& v_rel,
                                          double r_eff, double m_eff, const ContactCoeffs& c,
                                          RestitutionMode mode, double dt, Vec3& xi) {
  const double vn = v_rel.dot(n);
  const Vec3 vt = v_rel - vn * n;
  const double s = std::sqrt(r_eff * delta);
  const double sn = 2.0 * c.e_star * s;
  const double st = 8.0 * c.g_star * s;
  double fn = (2.0 / 3.0) * sn * delta - c.damp * std::sqrt(sn * m_eff) * vn;
  if (mode == RestitutionMode::kClipped && fn < 0.0) fn = 0.0;

  // Rotate the stored spring into the current tangent plane, keeping its length.
  const double xi2 = xi.squaredNorm();
  if (xi2 > 0.0) {
    xi -= xi.dot(n) * n;
    const double p2 = xi.squaredNorm();
    if (p2 > 0.0) xi *= std::sqrt(xi2 / p2);
  }
  xi += vt * dt;
  const double gt = c.damp * std::sqrt(st * m_eff);
  Vec3 ft = -st * xi - gt * vt;
  const double ft2 = ft.squaredNorm();
  const double fmax = c.friction * std::abs(fn);
  if (ft2 > fmax * fmax) {
    ft *= fmax / std::sqrt(ft2);
    xi = -(ft + gt * vt) / st;
  }
  return {fn * n + ft, fn, sn};
}

}  // namespace hxdem::internal
