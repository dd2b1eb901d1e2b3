// The pair kernel for AVX-512F (8 lanes); this file is compiled with
// -mavx512f and nothing else special (no FMA: see pair_kernel.h).
// GCC 12's _mm512_sqrt_pd trips -Wmaybe-uninitialized inside the header (its
// pass-through operand is deliberately undefined).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include "pair_kernel_view.h"

namespace hxdem::internal {
namespace {

constexpr int kW = 8;
typedef double V __attribute__((vector_size(kW * sizeof(double))));
typedef long VL __attribute__((vector_size(kW * sizeof(long))));
inline V Sqrt(V x) { return (V)_mm512_sqrt_pd((__m512d)x); }

#include "pair_kernel_body.h"

}  // namespace

void PairKernelAvx512(const PairBatchView& b, bool clipped, double dt) { Kernel(b, clipped, dt); }

}  // namespace hxdem::internal
