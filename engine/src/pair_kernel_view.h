// The pair batch as plain pointers, for the vector translation unit
// (pair_kernel_avx2.cc), which includes nothing but this, pair_kernel.h's
// plain structs and the intrinsics: see pair_kernel.h.
#pragma once

#include <cstdint>

namespace hxdem::internal {

struct PairBatchView {
  // Inputs, per staged pair (see PairBatch in pair_kernel.h for units).
  const double *dx, *dy, *dz, *r2, *ri, *rj, *vix, *viy, *viz, *wix, *wiy, *wiz, *inv_mi;
  const double *e_star, *g_star, *damp, *friction, *rolling;
  const int32_t *pair, *partner;
  // Read by index: the partner's v, w (3 doubles a particle) and 1 / m, and
  // the pair's stored tangential spring (3 doubles a listed pair).
  const double *v, *w, *inv_mass, *pair_xi;
  // Outputs: the updated spring, forces and torques.
  double *xix, *xiy, *xiz;
  double *fx, *fy, *fz, *tix, *tiy, *tiz, *tjx, *tjy, *tjz, *roll_i, *roll_j;
  long size;  // pairs, padded to a multiple of the vector width
  bool uniform;  // one pair type: e_star ... rolling hold it in element 0 only
};

// The vector kernel; `cdt`: RollingModel::kCdt (see PairKernel). REQUIRES:
// the CPU has AVX2.
void PairKernelAvx2(const PairBatchView& b, bool clipped, bool cdt, double dt);

}  // namespace hxdem::internal
