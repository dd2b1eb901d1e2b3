// The pair batch as plain pointers, for the vector translation unit
// (pair_kernel_avx2.cc), which includes nothing but this, pair_kernel.h's
// plain structs and the intrinsics: see pair_kernel.h.
#pragma once

#include <cstdint>

namespace hxdem::internal {

struct PairBatchView {
  // Inputs, per staged pair (see PairBatch in pair_kernel.h for units).
  const double *dx, *dy, *dz, *r2, *ri, *rj;
  const double *e_star, *g_star, *damp, *friction, *rolling;
  const int32_t *pair, *partner, *owner;
  // Read by index: both particles' v, w (3 doubles a particle) and 1 / m,
  // and the pair's stored tangential spring (3 doubles a listed pair), which
  // the write-back then updates.
  const double *v, *w, *inv_mass;
  double* pair_xi;
  // Particle and pair indices below these have another double after their
  // 3-vector in v, w and pair_xi (the kernel may load 4 doubles from there).
  long row_particles, row_pairs;
  // The write-back's targets (see PairBatch).
  const int32_t* rev_pos;
  double *owner_sum, *pair_partner;
  long owner_begin;  // owner_sum holds the owners from this index on
  bool ctorque;
  long count;  // the pairs; the lanes from here to `size` are padding
  long size;  // pairs, padded to a multiple of the vector width
  bool uniform;  // one pair type: e_star ... rolling hold it in element 0 only
  bool same_spheres;  // one radius and mass: every pair's R* and m* are these
  double same_r_eff, same_m_eff;
};

// The vector kernel; `cdt`: RollingModel::kCdt (see PairKernel). REQUIRES:
// the CPU has AVX2.
void PairKernelAvx2(const PairBatchView& b, bool clipped, bool cdt, double dt);

}  // namespace hxdem::internal
