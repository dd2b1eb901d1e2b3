#include "engine/src/pair_kernel.h"

#include <cstddef>

namespace hxdem::internal {

namespace {
constexpr int64_t kMaxWidth = 4;  // padding: a whole vector beyond the last pair
}  // namespace

void PairBatch::Reserve(int64_t n) {
  const size_t want = static_cast<size_t>(n + kMaxWidth);
  if (dx.size() >= want) return;
  for (std::vector<double>* v : {&dx, &dy, &dz, &r2, &ri, &rj, &dvx, &dvy, &dvz, &wix, &wiy, &wiz, &wjx, &wjy,
                                 &wjz, &inv_mi, &inv_mj, &e_star, &g_star, &damp, &friction, &rolling, &xix,
                                 &xiy, &xiz, &fx, &fy, &fz, &tix, &tiy, &tiz, &tjx, &tjy, &tjz, &roll_i, &roll_j}) {
    v->resize(want);
  }
  pair.resize(want);
  owner.resize(want);
}

PairBatchView PairBatch::View() {
  return {dx.data(),     dy.data(),     dz.data(),     r2.data(),      ri.data(),     rj.data(),
          dvx.data(),    dvy.data(),    dvz.data(),    wix.data(),     wiy.data(),    wiz.data(),
          wjx.data(),    wjy.data(),    wjz.data(),    inv_mi.data(),  inv_mj.data(), e_star.data(),
          g_star.data(), damp.data(),   friction.data(), rolling.data(), xix.data(),  xiy.data(),
          xiz.data(),    fx.data(),     fy.data(),     fz.data(),      tix.data(),    tiy.data(),
          tiz.data(),    tjx.data(),    tjy.data(),    tjz.data(),     roll_i.data(), roll_j.data(),
          static_cast<long>(size)};
}

void PairKernel(PairBatch& batch, bool clipped, double dt, int width) {
  if (batch.size == 0) return;
  // Pad the tail to a whole vector with copies of pair 0 (finite, touching),
  // so the padding lanes compute harmless values.
  const int64_t padded = (batch.size + width - 1) / width * width;
  for (std::vector<double>* v : {&batch.dx, &batch.dy, &batch.dz, &batch.r2, &batch.ri, &batch.rj, &batch.dvx,
                                 &batch.dvy, &batch.dvz, &batch.wix, &batch.wiy, &batch.wiz, &batch.wjx,
                                 &batch.wjy, &batch.wjz, &batch.inv_mi, &batch.inv_mj, &batch.e_star,
                                 &batch.g_star, &batch.damp, &batch.friction, &batch.rolling, &batch.xix,
                                 &batch.xiy, &batch.xiz}) {
    for (int64_t k = batch.size; k < padded; ++k) (*v)[k] = (*v)[0];
  }
  PairBatchView view = batch.View();
  view.size = static_cast<long>(padded);
#if defined(HXDEM_PAIR_KERNEL_X86)
  if (width == 4) {
    PairKernelAvx2(view, clipped, dt);
    return;
  }
#endif
  (void)clipped;
  (void)dt;
}

int PairKernelWidth() {
#if defined(HXDEM_PAIR_KERNEL_X86)
  if (__builtin_cpu_supports("avx2")) return 4;
#endif
  return 0;
}

}  // namespace hxdem::internal
