#include "engine/src/pair_kernel.h"

namespace hxdem::internal {

PairBatchView PairBatch::View() {
  return {dx,       dy,       dz,        r2,           ri,
          rj,       e_star,   g_star,    damp,         friction,
          rolling,  pair,     partner,   owner,        v,
          w,        inv_mass, pair_xi,   static_cast<long>(row_particles), static_cast<long>(row_pairs),
          rev_pos,      owner_sum,
          pair_partner, static_cast<long>(owner_begin), ctorque, static_cast<long>(size),
          static_cast<long>(size), uniform, same_spheres, same_r_eff, same_m_eff};
}

namespace {

// Pads the index lanes [size, padded) with pair 0's (valid indices: the
// kernel reads by them). The padding lanes' other inputs are the stager's
// copies of a touching pair (its compress tables repeat the first selected
// lane) or an earlier pair's values or zeros: their results are ignored.
void Pad(PairBatch& batch, int64_t padded) {
  for (int64_t k = batch.size; k < padded; ++k) {
    batch.pair[k] = batch.pair[0], batch.partner[k] = batch.partner[0], batch.owner[k] = batch.owner[0];
  }
}

}  // namespace

void PairKernel(PairBatch& batch, bool clipped, bool cdt, double dt, int width) {
  if (batch.size == 0 || width <= 0) return;
  const int64_t padded = (batch.size + width - 1) / width * width;
  if (padded > batch.size) Pad(batch, padded);  // a full batch needs none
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

void StagePairs(const PairStageView& s, PairBatch& batch, int64_t begin, int64_t end, PairFlush flush,
                void* context) {
#if defined(HXDEM_PAIR_KERNEL_X86)
  StagePairsAvx2(s, batch, begin, end, flush, context);
#else
  (void)s, (void)batch, (void)begin, (void)end, (void)flush, (void)context;
#endif
}

int PairKernelWidth() {
#if defined(HXDEM_PAIR_KERNEL_X86)
  if (__builtin_cpu_supports("avx2")) return 4;
#endif
  return 0;
}

}  // namespace hxdem::internal
