// The pair batch as plain pointers, for the vector translation unit
// (pair_kernel_avx2.cc), which includes nothing but this and the
// intrinsics: see pair_kernel.h.
#pragma once

namespace hxdem::internal {

struct PairBatchView {
  // Inputs (see PairBatch in pair_kernel.h for units).
  const double *dx, *dy, *dz, *r2, *ri, *rj, *dvx, *dvy, *dvz, *wix, *wiy, *wiz, *wjx, *wjy, *wjz;
  const double *inv_mi, *inv_mj, *e_star, *g_star, *damp, *friction, *rolling;
  // In and out.
  double *xix, *xiy, *xiz;
  // Outputs.
  double *fx, *fy, *fz, *tix, *tiy, *tiz, *tjx, *tjy, *tjz, *roll_i, *roll_j;
  long size;  // pairs, padded to a multiple of the vector width
  bool uniform;  // one pair type: e_star ... rolling hold it in element 0 only
};

// The vector kernel; `cdt`: RollingModel::kCdt (see PairKernel). REQUIRES:
// the CPU has AVX2.
void PairKernelAvx2(const PairBatchView& b, bool clipped, bool cdt, double dt);

}  // namespace hxdem::internal
