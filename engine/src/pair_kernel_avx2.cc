// The pair kernel for AVX2 (4 lanes); this file is compiled with -mavx2 and
// nothing else special (no FMA: see pair_kernel.h).
#include <immintrin.h>

#include "engine/src/pair_kernel_view.h"

namespace hxdem::internal {
namespace {

constexpr int kW = 4;
typedef double V __attribute__((vector_size(kW * sizeof(double))));
typedef long VL __attribute__((vector_size(kW * sizeof(long))));
inline V Sqrt(V x) { return (V)_mm256_sqrt_pd((__m256d)x); }
inline V Broadcast(double x) { return (V)_mm256_set1_pd(x); }
inline bool Any(VL mask) { return _mm256_movemask_pd((__m256d)mask) != 0; }

#include "engine/src/pair_kernel_body.h"

}  // namespace

void PairKernelAvx2(const PairBatchView& b, bool clipped, bool cdt, double dt) {
  if (cdt) {
    Kernel<true>(b, clipped, dt);
  } else {
    Kernel<false>(b, clipped, dt);
  }
}

}  // namespace hxdem::internal
