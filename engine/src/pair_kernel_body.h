// The vector kernel's body (see pair_kernel.h). Included by
// pair_kernel_avx2.cc inside an anonymous namespace, after they define the lane count kW, the vector types V
// (kW doubles) and VL (kW int64), V Sqrt(V) (IEEE square root), V Broadcast(double), bool Any(VL) (some
// lane of a comparison's mask is set), VL Index(const int32_t*) (kW indices, widened),
// V Gather(const double*, VL) (base[idx] in each lane), Gather3 (the three components of 3-vectors
// by index: the values three Gathers give) and Emit (writes one vector's results back: see
// pair_kernel_avx2.cc).
//
// Each line mirrors the scalar code it replaces (the pair loop in
// simulation.cc and HertzMindlin in contact_hertz_mindlin.h), with the same
// operations in the same order: Eigen evaluates a 3-vector dot product as
// (a0 b0 + a1 b1) + a2 b2 and everything else component by component, and
// this build contracts no multiply-add. Do not "simplify" one without the
// other: determinism_test compares the two paths bitwise.

inline V Load(const double* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline V Abs(V x) {  // clears the sign bit, as std::abs (|-0| = +0)
  return (V)((VL)x & (VL{} + 0x7fffffffffffffffL));
}
inline V Dot(V ax, V ay, V az, V bx, V by, V bz) { return (ax * bx + ay * by) + az * bz; }
// A pair coefficient: per pair, or the one pair type's in element 0 (b.uniform).
inline V Coeff(const double* p, long s, bool uniform) { return uniform ? Broadcast(p[0]) : Load(p + s); }

// kCdtRolling: add the cdt rolling torque (rolling_friction.h, Cdt) to both
// sides' torques, as the scalar pair loop does after HertzMindlin; otherwise
// the pair's rolling term is the constant-torque magnitude in roll_i, roll_j.
template <bool kCdtRolling>
void Kernel(const PairBatchView& b, bool clipped, double dt) {
  const V zero = V{};
  for (long s = 0; s < b.size; s += kW) {
    // Geometry (pair loop).
    const V dx = Load(b.dx + s), dy = Load(b.dy + s), dz = Load(b.dz + s);
    const V ri = Load(b.ri + s), rj = Load(b.rj + s);
    const V rs = ri + rj;
    const V dist = Sqrt(Load(b.r2 + s));
    const V nx = dx / dist, ny = dy / dist, nz = dz / dist;
    const V delta = rs - dist;
    const V ci = ri - 0.5 * delta, cj = rj - 0.5 * delta;
    // vrel = v_i - v_j - ci w_i x n - cj w_j x n
    // Both particles' values and the stored spring, read by index.
    const VL i = Index(b.owner + s), i3 = i + i + i;
    const VL j = Index(b.partner + s), j3 = j + j + j;
    const VL k = Index(b.pair + s), k3 = k + k + k;
    V wix, wiy, wiz, wjx, wjy, wjz, vix, viy, viz, vjx, vjy, vjz;
    Gather3(b.w, b.owner + s, i3, b.row_particles, wix, wiy, wiz);
    Gather3(b.w, b.partner + s, j3, b.row_particles, wjx, wjy, wjz);
    Gather3(b.v, b.owner + s, i3, b.row_particles, vix, viy, viz);
    Gather3(b.v, b.partner + s, j3, b.row_particles, vjx, vjy, vjz);
    const V dvx = vix - vjx, dvy = viy - vjy, dvz = viz - vjz;
    const V vrx = (dvx - ci * (wiy * nz - wiz * ny)) - cj * (wjy * nz - wjz * ny);
    const V vry = (dvy - ci * (wiz * nx - wix * nz)) - cj * (wjz * nx - wjx * nz);
    const V vrz = (dvz - ci * (wix * ny - wiy * nx)) - cj * (wjx * ny - wjy * nx);
    const V r_eff = b.same_spheres ? Broadcast(b.same_r_eff) : ri * rj / rs;
    const V m_eff =
        b.same_spheres ? Broadcast(b.same_m_eff) : 1.0 / (Gather(b.inv_mass, i) + Gather(b.inv_mass, j));
    const V e_star = Coeff(b.e_star, s, b.uniform), g_star = Coeff(b.g_star, s, b.uniform);
    const V damp = Coeff(b.damp, s, b.uniform);

    // HertzMindlin.
    const V vn = Dot(vrx, vry, vrz, nx, ny, nz);
    const V vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
    const V sq = Sqrt(r_eff * delta);
    const V sn = 2.0 * e_star * sq;
    const V st = 8.0 * g_star * sq;
    V fn = (2.0 / 3.0) * sn * delta - damp * Sqrt(sn * m_eff) * vn;
    if (clipped) fn = fn < zero ? zero : fn;
    // Rotate the stored spring into the tangent plane, keeping its length.
    V xix, xiy, xiz;
    Gather3(b.pair_xi, b.pair + s, k3, b.row_pairs, xix, xiy, xiz);
    const V xi2 = Dot(xix, xiy, xiz, xix, xiy, xiz);
    {
      const V dn = Dot(xix, xiy, xiz, nx, ny, nz);
      const V px = xix - dn * nx, py = xiy - dn * ny, pz = xiz - dn * nz;
      const V p2 = Dot(px, py, pz, px, py, pz);
      const V scale = Sqrt(xi2 / p2);
      const auto rotate = xi2 > zero, rescale = p2 > zero;
      xix = rotate ? (rescale ? px * scale : px) : xix;
      xiy = rotate ? (rescale ? py * scale : py) : xiy;
      xiz = rotate ? (rescale ? pz * scale : pz) : xiz;
    }
    xix = xix + vtx * dt;
    xiy = xiy + vty * dt;
    xiz = xiz + vtz * dt;
    const V gt = damp * Sqrt(st * m_eff);
    V ftx = -st * xix - gt * vtx, fty = -st * xiy - gt * vty, ftz = -st * xiz - gt * vtz;
    const V ft2 = Dot(ftx, fty, ftz, ftx, fty, ftz);
    const V fabs_n = Abs(fn);
    const V fmax = Coeff(b.friction, s, b.uniform) * fabs_n;
    // Coulomb sliding. Skipped when no lane slides (most vectors of a bed at
    // rest): it is four of the kernel's ten divisions and one of its six
    // square roots, and skipping it selects nothing different.
    if (const auto slide = ft2 > fmax * fmax; Any(slide)) {
      const V cap = fmax / Sqrt(ft2);
      const V cx = ftx * cap, cy = fty * cap, cz = ftz * cap;
      xix = slide ? -(cx + gt * vtx) / st : xix;
      xiy = slide ? -(cy + gt * vty) / st : xiy;
      xiz = slide ? -(cz + gt * vtz) / st : xiz;
      ftx = slide ? cx : ftx;
      fty = slide ? cy : fty;
      ftz = slide ? cz : ftz;
    }
    const V fx = fn * nx + ftx, fy = fn * ny + fty, fz = fn * nz + ftz;

    // Torques (pair loop): ft = F - F_n n, t_i = -ci n x ft, t_j = -cj n x ft.
    const V tx = fx - fn * nx, ty = fy - fn * ny, tz = fz - fn * nz;
    const V nxftx = ny * tz - nz * ty, nxfty = nz * tx - nx * tz, nxftz = nx * ty - ny * tx;
    const V mci = -ci, mcj = -cj;
    const V rolling = Coeff(b.rolling, s, b.uniform);
    if constexpr (kCdtRolling) {
      // Cdt(mu_r, (2/3) S_n delta, R*, n, w_i - w_j): t = (mu_r F_n,el R* /
      // |w_r|) w_r, t -= (t . n) n; zero where w_r = 0 (the scalar returns
      // early there; the select drops this lane's inf/NaN). t_i -= t, t_j += t.
      const V wrx = wix - wjx, wry = wiy - wjy, wrz = wiz - wjz;
      const V wr2 = Dot(wrx, wry, wrz, wrx, wry, wrz);
      const V fn_el = (2.0 / 3.0) * sn * delta;
      const V mag = rolling * fn_el * r_eff / Sqrt(wr2);
      V trx = mag * wrx, try_ = mag * wry, trz = mag * wrz;
      const V tn = Dot(trx, try_, trz, nx, ny, nz);
      trx = trx - tn * nx;
      try_ = try_ - tn * ny;
      trz = trz - tn * nz;
      const auto spins = wr2 > zero;
      trx = spins ? trx : zero;
      try_ = spins ? try_ : zero;
      trz = spins ? trz : zero;
      Emit(b, s, xix, xiy, xiz, fx, fy, fz, mci * nxftx - trx, mci * nxfty - try_, mci * nxftz - trz,
           mcj * nxftx + trx, mcj * nxfty + try_, mcj * nxftz + trz, zero, zero);
    } else {
      Emit(b, s, xix, xiy, xiz, fx, fy, fz, mci * nxftx, mci * nxfty, mci * nxftz, mcj * nxftx, mcj * nxfty,
           mcj * nxftz, rolling * fabs_n * ci, rolling * fabs_n * cj);
    }
  }
}
