#include "engine/src/pair_kernel.h"

#include <initializer_list>

namespace hxdem::internal {

PairBatchView PairBatch::View() {
  return {dx,  dy,  dz,  r2,  ri,  rj,  dvx, dvy, dvz, wix, wiy,    wiz,    wjx, wjy, wjz, inv_mi, inv_mj, e_star,
          g_star, damp, friction, rolling, xix, xiy, xiz, fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz, roll_i, roll_j,
          static_cast<long>(size), uniform};
}

void PairKernel(PairBatch& batch, bool clipped, bool cdt, double dt, int width) {
  if (batch.size == 0) return;
  // Pad the tail to a whole vector with copies of pair 0 (finite, touching),
  // so the padding lanes compute harmless values.
  const int64_t padded = (batch.size + width - 1) / width * width;
  for (double* v : {batch.dx, batch.dy, batch.dz, batch.r2, batch.ri, batch.rj, batch.dvx, batch.dvy, batch.dvz,
                    batch.wix, batch.wiy, batch.wiz, batch.wjx, batch.wjy, batch.wjz, batch.inv_mi, batch.inv_mj,
                    batch.xix, batch.xiy, batch.xiz}) {
    for (int64_t k = batch.size; k < padded; ++k) v[k] = v[0];
  }
  if (!batch.uniform) {
    for (double* v : {batch.e_star, batch.g_star, batch.damp, batch.friction, batch.rolling}) {
      for (int64_t k = batch.size; k < padded; ++k) v[k] = v[0];
    }
  }
  PairBatchView view = batch.View();
  view.size = static_cast<long>(padded);
#if defined(HXDEM_PAIR_KERNEL_X86)
  if (width == 4) {
    PairKernelAvx2(view, clipped, cdt, dt);
    return;
  }
#endif
  (void)clipped;
  (void)cdt;
  (void)dt;
}

int PairKernelWidth() {
#if defined(HXDEM_PAIR_KERNEL_X86)
  if (__builtin_cpu_supports("avx2")) return 4;
#endif
  return 0;
}

}  // namespace hxdem::internal
