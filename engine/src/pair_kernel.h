// Vectorised Hertz-Mindlin pair kernel (internal).
//
// The stager (StagePairs, called by simulation.cc's PairForcesBatched) tests
// a block's listed pairs for touching 4 at a time and collects the touching
// ones into a structure-of-arrays batch (PairBatch), this kernel computes
// their forces 4 pairs at a time (AVX2, where the CPU has it; chosen at run
// time), and the pair loop writes the results back. It computes exactly what the scalar
// path (contact_hertz_mindlin.h, HertzMindlin, and the pair loop around it)
// computes: the same IEEE operations in the same order on each lane, no fused
// multiply-add, no reciprocal approximations; branches become selects. So the
// two paths agree bitwise (tests/engine/determinism_test.cc checks it), and
// results do not depend on the CPU's vector width.
//
// It covers every rolling model but EPSD: those whose pair term is the
// constant-torque magnitude (constant torque with and without the stick
// limit), none, and cdt (a per-pair torque from the pair's relative spin and
// elastic normal force, added to both sides' torques in the kernel). EPSD
// (per-pair torque history) runs on the scalar path.
//
// The vector code lives in its own translation unit (pair_kernel_avx2.cc),
// compiled with that instruction set only, and uses no inline functions
// shared with the rest of the engine, so no AVX code can leak into code that
// runs on a CPU without it. The body (pair_kernel_body.h) is written for any
// lane count; an 8-lane AVX-512 build of it was measured slower than this one
// and than the scalar path on the benchmark bed (Xeon, Sapphire Rapids class,
// 1,000 steps of the 12,000-sphere bed, CPU time: 3.4-3.6 s against 2.7-3.3 s
// for AVX2 and 2.9-3.4 s scalar, interleaved): the pair loop is bound by
// memory, not arithmetic, and short 512-bit bursts between scalar code cost
// more than they save.
#pragma once

#include <cstdint>

#include "engine/src/pair_kernel_view.h"

namespace hxdem::internal {

// One block's touching pairs, structure of arrays, of fixed capacity: the
// stager (StagePairs) appends at most kPairBatch pairs, then the kernel
// computes them and writes their results back. Fixed-size member arrays (not
// vectors): every field sits at a constant offset from the batch's address,
// so no data pointer is reloaded after a store. The stager fills only what it
// has in registers after the touching test (x_i - x_j, |d|^2, r_i, r_j and
// the pair, partner and owner index); the kernel reads both particles' v, w,
// 1/m and the pair's stored spring by index from the arrays named below (a
// 3-vector as one 4-double load and a transpose, but the arrays' last, which
// AVX2 gathers read; 1/m by a gather, unless `same_spheres`), and writes each vector's results straight to their slots (no
// output lanes). The whole batch (11 x 68 x 8 B = 6 KB) stays in the L1
// cache between staging and computing.
inline constexpr int kPairBatch = 64;
inline constexpr int kPairBatchCapacity = kPairBatch + 4;  // a whole vector of padding
struct PairBatch {
  using Lane = double[kPairBatchCapacity];
  // Inputs, per pair.
  alignas(64) Lane dx, dy, dz;         // x_i - x_j, minimum image [m]
  Lane r2;                             // |d|^2 [m^2]
  Lane ri, rj;                         // radii [m]
  // ContactCoeffs per pair; unless `uniform`, then lane 0 holds the one pair
  // type's coefficients for every pair.
  Lane e_star, g_star, damp, friction, rolling;
  alignas(16) int32_t pair[kPairBatchCapacity];  // pair index k
  alignas(16) int32_t partner[kPairBatchCapacity];  // its partner j
  alignas(16) int32_t owner[kPairBatchCapacity];  // its owner i
  int64_t size = 0;
  bool uniform = false;                // one pair type: coefficients in lane 0 only
  // Every particle of one radius and mass (Impl::same_spheres): each pair's
  // effective radius and mass are these (computed as the kernel would), and
  // 1/m is not read.
  bool same_spheres = false;
  double same_r_eff = 0.0, same_m_eff = 0.0;
  // Read by index by the kernel: v, w (3 doubles a particle, Vec3 arrays),
  // 1 / m per particle, and the tangential spring of every listed pair (3
  // doubles a pair, oriented for the owner [m]), which it then updates.
  const double* v = nullptr;
  const double* w = nullptr;
  const double* inv_mass = nullptr;
  double* pair_xi = nullptr;
  // The particle count - 1 and the listed pair count - 1: the kernel loads a
  // particle's v or w, or a pair's spring, below these as 4 doubles (the
  // 3-vector and the next one's first component).
  int64_t row_particles = 0;
  int64_t row_pairs = 0;
  // Where the kernel writes the results (simulation.cc, Impl): the owner's
  // side summed into owner_sum (one PairSide, 7 doubles, a particle: force
  // [N], torque [N m] with cdt's rolling torque, and if `ctorque` the
  // constant-torque magnitude mu_r |F_n| r_c [N m]) in pair order (the batch
  // holds the pairs in pair order); the partner's side (force on the owner,
  // the partner's torque, its magnitude or 0) to its reverse-index slot
  // pair_partner[rev_pos[k]]. The same sums as the scalar path's Vec3 +=.
  // owner_sum's first entry is owner `owner_begin`'s (the block's first
  // owner when the sums are a block's scratch, 0 when they are per particle).
  const int32_t* rev_pos = nullptr;
  double* owner_sum = nullptr;
  int64_t owner_begin = 0;
  double* pair_partner = nullptr;
  bool ctorque = false;  // a constant-torque rolling model: sum the magnitudes

  PairBatchView View();
};

// What StagePairs reads and writes, as plain pointers.
struct PairStageView {
  const double* x;            // positions, 3 doubles a particle
  const double* radius;       // per particle
  const int32_t* start;       // PairList::start
  const int32_t* partner;     // PairList::j
  const int32_t* rev_pos;     // PairList::rev_pos
  const uint8_t* image;       // PairList::image
  int64_t pairs;              // listed pairs (the length of partner, image, touching)
  int64_t particles;          // the length of x and radius
  bool same_radius;           // every radius is radius[0]: r_j is r_i, not read
  double length[3];           // Periodicity::length (Shift's lengths)
  uint8_t* touching;          // the pair loop's touching flags (see simulation.cc)
  double* pair_xi;            // tangential springs, 3 doubles a listed pair
  double* pair_partner;       // partner-side results, 7 doubles (one PairSide) a slot
};

// Called by StagePairs with the batch holding `size` staged pairs: computes
// and writes them back; the batch is then reused.
using PairFlush = void (*)(void* context, int64_t size);

// The vector path's pair loop up to the kernel, for owners [begin, end): tests
// every listed pair of theirs for touching, 4 listed pairs at a time (x_j
// read as the kernel reads a 3-vector, r_j by 4 loads or, with same_radius, r_i), with the scalar pair loop's operations (minimum
// image by the stored image code, |d|^2 as Eigen's squaredNorm, apart when
// |d|^2 >= (r_i + r_j)^2); a pair found apart whose flag says touching gets
// zero spring and partner-side results and flag 0, as on the scalar path;
// the touching ones are appended to `batch` in pair order, and `flush` is
// called whenever it may not hold 4 more, and at the end. REQUIRES:
// PairKernelWidth() == 4.
void StagePairs(const PairStageView& s, PairBatch& batch, int64_t begin, int64_t end, PairFlush flush,
                void* context);
// StagePairs' AVX2 body (pair_kernel_avx2.cc). REQUIRES: the CPU has AVX2.
void StagePairsAvx2(const PairStageView& s, PairBatch& batch, int64_t begin, int64_t end, PairFlush flush,
                    void* context);

// Computes pairs [0, batch.size) of the batch and writes their results
// back (see PairBatch); the padding lanes beyond it are computed from the
// stager's copies of a touching pair (or an earlier pair's inputs) and
// ignored. `clipped`: F_n >= 0 (RestitutionMode::kClipped). `cdt`:
// RollingModel::kCdt, whose per-pair torque is added to both sides' torques;
// otherwise the constant-torque magnitudes are summed where
// `batch.ctorque`. `width` is PairKernelWidth() (4).
void PairKernel(PairBatch& batch, bool clipped, bool cdt, double dt, int width);

// The lanes of the kernel this CPU runs: 4 (AVX2), or 0 (none: use the
// scalar path).
int PairKernelWidth();

}  // namespace hxdem::internal
