// Particle-wall contacts as the step evaluates them (the gather stage): finite
// planes (the moving baffle among them) and cylinders along y (the tubes).
// Internal header. Same law as a pair (contact_hertz_mindlin.h) with R* = R of
// the particle and m* = m (the wall is rigid and does not move under load);
// the rolling variants of rolling_friction.h with w_rel = w_i.
//
// Out of line on purpose: only the few particles with wall candidates (a
// layer one diameter thick along each wall) come here, and inlined into the
// gather loop this code's registers made the compiler spill that loop's sums
// for every particle.
#pragma once

#include <cstdint>

#include "engine/src/contact_hertz_mindlin.h"
#include "hxdem/contact_options.h"
#include "hxdem/vec.h"
#include "hxdem/walls.h"

namespace hxdem::internal {

// What the wall contacts of the step read and write: the simulation's arrays,
// as plain pointers (valid for one gather pass).
struct WallContactView {
  const Wall* walls = nullptr;
  const int32_t* wall_id = nullptr;  // the particle-wall list (CSR by particle)
  Vec3* wall_xi = nullptr;           // tangential spring per listed particle-wall pair
  Vec3* wall_mr = nullptr;           // EPSD rolling torque history (nullptr unless EPSD)
  const ContactCoeffs* coeffs = nullptr;  // [particle material * coeff_stride + wall material]
  int coeff_stride = 0;
  const ContactOptions* contact = nullptr;
  double dt = 0.0;
  const Vec3* v = nullptr;  // the particles' half-step velocities and spins
  const Vec3* w = nullptr;
  const double* inv_mass = nullptr;
  const double* inv_inertia = nullptr;
  const int32_t* material = nullptr;
};

// One particle's sums: force [N], torque [N m] and, for the constant-torque
// rolling variants, the rolling resistance available [N m].
struct WallSums {
  Vec3 force;
  Vec3 torque;
  double roll;
};

// Adds the contacts of particle i (centre xi, radius ri) with the listed
// walls k in [k_begin, k_end) to its sums, in list order. A listed wall the
// particle does not touch has its history zeroed. REQUIRES: k_begin < k_end.
void AddWallContacts(const WallContactView& in, int64_t i, const Vec3& xi, double ri, int32_t k_begin,
                     int32_t k_end, WallSums& sums);

}  // namespace hxdem::internal
