// The pair kernel and the touching test for AVX2 (4 lanes); this file is
// compiled with -mavx2 and nothing else special (no FMA: see pair_kernel.h).
// It includes the intrinsics and pair_kernel.h's plain structs only (whose
// implicit constructors it never uses), so no inline function compiled here
// can be picked for code that runs on a CPU without AVX2.
#include <immintrin.h>

#include "engine/src/pair_kernel.h"

namespace hxdem::internal {
namespace {

constexpr int kW = 4;
typedef double V __attribute__((vector_size(kW * sizeof(double))));
typedef long VL __attribute__((vector_size(kW * sizeof(long))));
inline V Sqrt(V x) { return (V)_mm256_sqrt_pd((__m256d)x); }
inline V Broadcast(double x) { return (V)_mm256_set1_pd(x); }
inline bool Any(VL mask) { return _mm256_movemask_pd((__m256d)mask) != 0; }
// 4 int32 indices, widened.
inline VL Index(const int32_t* p) {
  return (VL)_mm256_cvtepi32_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}
// base[idx[l]] in lane l.
inline V Gather(const double* base, VL idx) { return (V)_mm256_i64gather_pd(base, (__m256i)idx, 8); }

// The components of the 3-vectors base[3 a .. 3 a + 2], ... (one a lane) as
// three vectors (x, y, z), where the array holds a double after each of
// them: each lane's 3-vector is one 32-byte load, and a partial transpose
// makes the components: 4 loads and 7 shuffles instead of three gathers.
// With these (and r_j by 4 loads in the stager) the 12k bed steps in 0.72x
// the time of the all-gather kernel on one thread of an AMD EPYC VM
// (bench/README.md, 21 Dec 2026); the results are the same bits.
__attribute__((always_inline)) inline void Rows3(const double* base, long a, long b, long c, long d, __m256d& x,
                                                 __m256d& y, __m256d& z) {
  const __m256d r0 = _mm256_loadu_pd(base + 3 * a), r1 = _mm256_loadu_pd(base + 3 * b);
  const __m256d r2 = _mm256_loadu_pd(base + 3 * c), r3 = _mm256_loadu_pd(base + 3 * d);
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);  // (x0 x1 z0 z1), (y0 y1 . .)
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  x = _mm256_permute2f128_pd(t0, t2, 0x20);
  y = _mm256_permute2f128_pd(t1, t3, 0x20);
  z = _mm256_permute2f128_pd(t0, t2, 0x31);
}

// The components of the 3-vectors base[3 a .. 3 a + 2], ... (index3 = 3 x
// the lanes' indices), as three gathers by index3 would give them: by Rows3
// where every index is below `limit` (the array holds a double after each of
// these 3-vectors), else (one of them is the array's last) by the gathers.
__attribute__((always_inline)) inline void Rows3OrGather(const double* base, long a, long b, long c, long d,
                                                         long limit, __m256i index3, __m256d& x, __m256d& y,
                                                         __m256d& z) {
  if (__builtin_expect((a < limit) & (b < limit) & (c < limit) & (d < limit), 1)) {
    Rows3(base, a, b, c, d, x, y, z);
    return;
  }
  x = _mm256_i64gather_pd(base, index3, 8);
  y = _mm256_i64gather_pd(base + 1, index3, 8);
  z = _mm256_i64gather_pd(base + 2, index3, 8);
}

// Rows3OrGather for the kernel's lanes: index[0..3], index3 = 3 index.
__attribute__((always_inline)) inline void Gather3(const double* base, const int32_t* index, VL index3, long limit,
                                                   V& x, V& y, V& z) {
  __m256d rx, ry, rz;
  Rows3OrGather(base, index[0], index[1], index[2], index[3], limit, (__m256i)index3, rx, ry, rz);
  x = (V)rx, y = (V)ry, z = (V)rz;
}

// 4 x 4 transpose: row l = (a[l], b[l], c[l], d[l]).
inline void Transpose(__m256d a, __m256d b, __m256d c, __m256d d, __m256d row[4]) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);
  const __m256d t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d);
  row[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  row[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  row[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  row[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// Writes the results of lanes s.. (the real pairs among them) back, as the
// scalar pair loop: the updated spring to pair_xi[k]; the owner's side
// (F, t_i, roll_i) added to owner_sum[i] (PairSide: force 3, torque 3, roll:
// each component one addition, lanes in pair order); the partner's side
// (F, t_j, roll_j or 0) to pair_partner[rev_pos[k]]. Rows of 4 doubles by
// transposes: (F, t_i.x) and (t_j, roll_j) are one store each.
// Always inlined: as a call, its 14 vector arguments went through the stack.
__attribute__((always_inline)) inline void Emit(const PairBatchView& b, long s, V xix, V xiy, V xiz, V fx, V fy,
                                                V fz, V tix, V tiy, V tiz, V tjx, V tjy, V tjz, V roll_i,
                                                V roll_j) {
  const long n = b.count - s < kW ? b.count - s : kW;
  __m256d a[4], d[4];
  Transpose((__m256d)fx, (__m256d)fy, (__m256d)fz, (__m256d)tix, a);
  Transpose((__m256d)tjx, (__m256d)tjy, (__m256d)tjz, b.ctorque ? (__m256d)roll_j : _mm256_setzero_pd(), d);
  const __m256d t02 = _mm256_unpacklo_pd((__m256d)tiy, (__m256d)tiz);
  const __m256d t13 = _mm256_unpackhi_pd((__m256d)tiy, (__m256d)tiz);
  const __m128d t[4] = {_mm256_castpd256_pd128(t02), _mm256_castpd256_pd128(t13), _mm256_extractf128_pd(t02, 1),
                        _mm256_extractf128_pd(t13, 1)};
  const __m256d s02 = _mm256_unpacklo_pd((__m256d)xix, (__m256d)xiy);
  const __m256d s13 = _mm256_unpackhi_pd((__m256d)xix, (__m256d)xiy);
  const __m128d sxy[4] = {_mm256_castpd256_pd128(s02), _mm256_castpd256_pd128(s13), _mm256_extractf128_pd(s02, 1),
                          _mm256_extractf128_pd(s13, 1)};
  const __m128d z01 = _mm256_castpd256_pd128((__m256d)xiz), z23 = _mm256_extractf128_pd((__m256d)xiz, 1);
  const __m128d sz[4] = {z01, _mm_unpackhi_pd(z01, z01), z23, _mm_unpackhi_pd(z23, z23)};
  for (long l = 0; l < n; ++l) {
    const int64_t k = b.pair[s + l];
    double* xi = b.pair_xi + 3 * k;
    _mm_storeu_pd(xi, sxy[l]);
    _mm_store_sd(xi + 2, sz[l]);
    double* o = b.owner_sum + 7 * (int64_t(b.owner[s + l]) - b.owner_begin);
    _mm256_storeu_pd(o, _mm256_add_pd(_mm256_loadu_pd(o), a[l]));
    _mm_storeu_pd(o + 4, _mm_add_pd(_mm_loadu_pd(o + 4), t[l]));
    if (b.ctorque) o[6] += roll_i[l];
    double* p = b.pair_partner + 7 * int64_t(b.rev_pos[k]);
    _mm256_storeu_pd(p, a[l]);      // F, then t_j over the 4th double
    _mm256_storeu_pd(p + 3, d[l]);  // t_j, roll_j
  }
}

#include "engine/src/pair_kernel_body.h"

// Compress tables: for a 4-bit mask of lanes, the selected lanes' indices
// first (as 32-bit halves of doubles, for vpermd, and as lanes), computed at
// compile time (no start-up code in this file).
struct CompressTables {
  int32_t halves[16][8];
  int32_t lanes[16][4];
  constexpr CompressTables() : halves{}, lanes{} {
    for (int m = 0; m < 16; ++m) {
      int n = 0;
      for (int l = 0; l < 4; ++l) {
        if (m & (1 << l)) lanes[m][n++] = l;
      }
      // The lanes after the selected ones repeat the first selected lane: a
      // batch's padding lanes then hold a real touching pair's values.
      for (int l = n; l < 4; ++l) lanes[m][l] = lanes[m][0];
      for (int l = 0; l < 4; ++l) halves[m][2 * l] = 2 * lanes[m][l], halves[m][2 * l + 1] = 2 * lanes[m][l] + 1;
    }
  }
};
alignas(32) constexpr CompressTables kCompress{};

// The bytes p[k..k+3] of pairs k..k+3 as one word, those of the lanes not in
// use (`keep` clears them) zero; no byte from `size` on is read (the array's
// length, or where the bytes another thread may write begin).
__attribute__((noinline)) uint32_t LaneBytesAtEnd(const uint8_t* p, int64_t k, int64_t size) {
  uint32_t u = 0;
  for (int l = 0; k + l < size && l < 4; ++l) u |= uint32_t(p[k + l]) << (8 * l);
  return u;
}
inline uint32_t LaneBytes(const uint8_t* p, int64_t k, uint32_t keep, int64_t size) {
  uint32_t u;
  if (__builtin_expect(k + 4 <= size, 1)) {
    __builtin_memcpy(&u, p + k, 4);
  } else {
    u = LaneBytesAtEnd(p, k, size);
  }
  return u & keep;
}

// Flags changed for some of the lanes of pairs k..k+3: a pair now touching
// gets flag 1; one now apart whose flag said touching gets zero spring and
// partner-side results (as the scalar path) and flag 0.
__attribute__((noinline)) void UpdateTouching(const PairStageView& s, int64_t k, int now, int changed) {
  for (int l = 0; l < 4; ++l) {
    if (!(changed & (1 << l))) continue;
    const int64_t q = k + l;
    if (now & (1 << l)) {
      s.touching[q] = 1;
      continue;
    }
    s.touching[q] = 0;
    double* xi = s.pair_xi + 3 * q;
    xi[0] = xi[1] = xi[2] = 0.0;
    double* side = s.pair_partner + 7 * int64_t(s.rev_pos[q]);
    for (int c = 0; c < 7; ++c) side[c] = 0.0;
  }
}

}  // namespace

void PairKernelAvx2(const PairBatchView& b, bool clipped, bool cdt, double dt) {
  if (cdt) {
    Kernel<true>(b, clipped, dt);
  } else {
    Kernel<false>(b, clipped, dt);
  }
}

void StagePairsAvx2(const PairStageView& view, PairBatch& b, int64_t begin, int64_t end, PairFlush flush,
                    void* context) {
  // Locals, not the view's fields: the flush call may not change them.
  const double* const x = view.x;
  const double* const radius = view.radius;
  const int32_t* const start = view.start;
  const int32_t* const partner = view.partner;
  const uint8_t* const image = view.image;
  const uint8_t* const touching = view.touching;
  const int64_t pairs = view.pairs;
  const int64_t block_pairs_end = start[end];
  const long last = view.particles - 1;  // x holds a double after the 3-vector of each particle below it
  const bool same_radius = view.same_radius;
  const __m128i iota = _mm_setr_epi32(0, 1, 2, 3);
  int64_t c = 0;
  for (int64_t i = begin; i < end; ++i) {
    const int64_t k_end = start[i + 1];
    int64_t k = start[i];
    if (k == k_end) continue;
    const __m256d xi = _mm256_set1_pd(x[3 * i]), yi = _mm256_set1_pd(x[3 * i + 1]),
                  zi = _mm256_set1_pd(x[3 * i + 2]);
    const __m256d ri = _mm256_set1_pd(radius[i]);
    for (; k < k_end; k += 4) {
      const int n = k_end - k < 4 ? static_cast<int>(k_end - k) : 4;
      if (c > kPairBatch - 4) {
        flush(context, c);
        c = 0;
      }
      // The lanes in use; the others load nothing (masked) and are dropped.
      const __m128i use = _mm_cmpgt_epi32(_mm_set1_epi32(n), iota);
      const __m128i j4 = _mm_maskload_epi32(partner + k, use);
      const __m256d use64 = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(use));
      const __m256i j1 = _mm256_cvtepi32_epi64(j4);
      const __m256i j3 = _mm256_add_epi64(_mm256_add_epi64(j1, j1), j1);
      const uint32_t keep = 0xffffffffu >> (32 - 8 * n);
      // d = x_i - x_j, then the stored periodic image (Periodicity::Shift).
      // x_j (the lanes not in use read particle 0's and are dropped).
      const long ja = _mm_cvtsi128_si32(j4), jb = _mm_extract_epi32(j4, 1), jc = _mm_extract_epi32(j4, 2),
                 jd = _mm_extract_epi32(j4, 3);
      __m256d xj, yj, zj;
      Rows3OrGather(x, ja, jb, jc, jd, last, j3, xj, yj, zj);
      __m256d dx = _mm256_sub_pd(xi, xj);
      __m256d dy = _mm256_sub_pd(yi, yj);
      __m256d dz = _mm256_sub_pd(zi, zj);
      if (const uint32_t img = LaneBytes(image, k, keep, pairs); img != 0) {
        const __m256i code = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(static_cast<int>(img)));
        __m256d* d[3] = {&dx, &dy, &dz};
        for (int a = 0; a < 3; ++a) {
          const __m256i sub = _mm256_set1_epi64x(1 << (2 * a)), add = _mm256_set1_epi64x(2 << (2 * a));
          const __m256d length = _mm256_set1_pd(view.length[a]);
          const __m256d da = *d[a];
          const __m256d minus = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(code, sub), sub));
          const __m256d plus = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(code, add), add));
          *d[a] = _mm256_blendv_pd(_mm256_blendv_pd(da, _mm256_add_pd(da, length), plus),
                                   _mm256_sub_pd(da, length), minus);
        }
      }
      // |d|^2 as Eigen's squaredNorm: (dx^2 + dy^2) + dz^2; apart when
      // |d|^2 >= (r_i + r_j)^2, so touching is its negation (NaN included).
      const __m256d r2 =
          _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
      const __m256d rj = same_radius ? ri : _mm256_setr_pd(radius[ja], radius[jb], radius[jc], radius[jd]);
      const __m256d rs = _mm256_add_pd(ri, rj);
      const int now = _mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(r2, _mm256_mul_pd(rs, rs), _CMP_NGE_UQ), use64));
      // Not past this block's pairs: another thread may be writing the next
      // block's flags.
      const uint32_t flags = LaneBytes(touching, k, keep, block_pairs_end);
      const int was = _mm_movemask_epi8(_mm_slli_epi16(_mm_cvtsi32_si128(static_cast<int>(flags)), 7)) & 0xF;
      if (__builtin_expect(now != was, 0)) UpdateTouching(view, k, now, now ^ was);
      if (now == 0) continue;
      // Append the touching lanes, in pair order: each field's selected lanes
      // moved to the front and stored as one vector (the rest is overwritten
      // by the next append or ignored).
      const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress.halves[now]));
      const __m128i lane = _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress.lanes[now]));
      auto put = [&](double* field, __m256d value) {
        _mm256_storeu_pd(field + c,
                         _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(value), perm)));
      };
      put(b.dx, dx);
      put(b.dy, dy);
      put(b.dz, dz);
      put(b.r2, r2);
      put(b.rj, rj);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(b.pair + c),
                       _mm_add_epi32(_mm_set1_epi32(static_cast<int32_t>(k)), lane));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(b.partner + c),
                       _mm_castps_si128(_mm_permutevar_ps(_mm_castsi128_ps(j4), lane)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(b.owner + c), _mm_set1_epi32(static_cast<int32_t>(i)));
      _mm256_storeu_pd(b.ri + c, ri);  // the owner's, the same in every lane
      c += __builtin_popcount(static_cast<unsigned>(now));
    }
  }
  if (c > 0) flush(context, c);
}

}  // namespace hxdem::internal
