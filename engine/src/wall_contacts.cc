#include "engine/src/wall_contacts.h"

#include <cmath>

#include "engine/src/rolling_friction.h"

namespace hxdem::internal {

void AddWallContacts(const WallContactView& in, int64_t i, const Vec3& xi, double ri, int32_t k_begin,
                     int32_t k_end, WallSums& sums) {
  Vec3& f = sums.force;
  Vec3& t = sums.torque;
  double& roll = sums.roll;
  const ContactOptions& co = *in.contact;
  const bool epsd = co.rolling_model == RollingModel::kEpsd;
  const bool ctorque =
      co.rolling_model == RollingModel::kConstantTorque || co.rolling_model == RollingModel::kConstantTorqueLiteral;
  const bool cdt = co.rolling_model == RollingModel::kCdt;
  const double dt = in.dt;
  for (int32_t k = k_begin; k < k_end; ++k) {
    const Wall& wall = in.walls[in.wall_id[k]];
    Vec3 nrm;
    double delta;
    if (wall.kind == WallKind::kPlane) {
      bool inside = true;
      for (int a = 0; a < 3; ++a) inside &= xi[a] >= wall.lo[a] && xi[a] <= wall.hi[a];
      const double dist = (xi - wall.point).dot(wall.normal);
      delta = ri - dist;
      if (!inside || dist <= -ri) delta = -1.0;
      nrm = wall.normal;
    } else {
      const double dx = xi[0] - wall.center[0], dz = xi[2] - wall.center[2];
      const double dist = std::sqrt(dx * dx + dz * dz);
      delta = wall.radius + ri - dist;
      nrm = Vec3(dx / dist, 0.0, dz / dist);
    }
    if (delta <= 0.0) {
      in.wall_xi[k].setZero();
      if (epsd) in.wall_mr[k].setZero();
      continue;
    }
    const double ci = ri - delta;  // centre to contact point (the wall does not deform)
    const Vec3 vrel = in.v[i] - wall.velocity - ci * in.w[i].cross(nrm);
    const double m_eff = 1.0 / in.inv_mass[i];
    const ContactCoeffs& c = in.coeffs[in.material[i] * in.coeff_stride + wall.material];
    const NormalTangentialForce nt =
        HertzMindlin(nrm, delta, vrel, ri, m_eff, c, co.restitution_mode, dt, in.wall_xi[k]);
    const Vec3 ft = nt.force - nt.fn * nrm;
    f += nt.force;
    t += -ci * nrm.cross(ft);
    const double fabs_n = std::abs(nt.fn);
    if (ctorque) {
      roll += c.rolling * fabs_n * ci;
    } else if (epsd) {
      const double ii = 1.0 / in.inv_inertia[i] + ci * ci * m_eff;
      t += Epsd(c.rolling, fabs_n, nt.sn, ri, ii, co.epsd_damping_ratio, nrm, in.w[i], dt, in.wall_mr[k]);
    } else if (cdt) {
      t -= Cdt(c.rolling, (2.0 / 3.0) * nt.sn * delta, ri - 0.5 * delta, nrm, in.w[i]);
    }
  }
}

}  // namespace hxdem::internal
