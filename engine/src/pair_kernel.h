// Vectorised Hertz-Mindlin pair kernel (internal).
//
// The pair loop (simulation.cc, PairForces) collects a block's touching pairs
// into a structure-of-arrays batch (PairBatch), this kernel computes their
// forces 4 pairs at a time (AVX2, where the CPU has it; chosen at run time),
// and the loop writes the results back. It computes exactly what the scalar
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
// pair loop fills at most kPairBatch pairs, then the kernel runs and the loop
// writes the results back. Fixed-size member arrays (not vectors): every field
// sits at a constant offset from the batch's address, so the loop's ~25 stores
// a pair are one instruction each, with no data pointer to reload after each
// store (the scattered stores through vectors' pointers were 60 % of the
// step's time before, more than the kernel saved). The whole batch (37 x 68 x
// 8 B = 20 KB) stays in the L1 cache between gathering, computing and
// scattering.
inline constexpr int kPairBatch = 64;
inline constexpr int kPairBatchCapacity = kPairBatch + 4;  // a whole vector of padding
struct PairBatch {
  using Lane = double[kPairBatchCapacity];
  // Inputs, per pair.
  alignas(64) Lane dx, dy, dz;         // x_i - x_j, minimum image [m]
  Lane r2;                             // |d|^2 [m^2]
  Lane ri, rj;                         // radii [m]
  Lane dvx, dvy, dvz;                  // v_i - v_j [m/s]
  Lane wix, wiy, wiz;                  // spins [rad/s]
  Lane wjx, wjy, wjz;
  Lane inv_mi, inv_mj;                 // [1/kg]
  // ContactCoeffs per pair; unless `uniform`, then lane 0 holds the one pair
  // type's coefficients for every pair.
  Lane e_star, g_star, damp, friction, rolling;
  // In and out: tangential spring (oriented for the owner) [m].
  Lane xix, xiy, xiz;
  // Outputs: force on the owner [N], torques on owner and partner [N m] (cdt
  // rolling included), the constant-torque magnitudes mu_r |F_n| r_c of both
  // sides [N m] (not written for cdt).
  Lane fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz, roll_i, roll_j;
  int32_t pair[kPairBatchCapacity];    // pair index k
  int32_t owner[kPairBatchCapacity];   // its owner i
  int64_t size = 0;
  bool uniform = false;                // one pair type: coefficients in lane 0 only

  PairBatchView View();
};

// Computes pairs [0, batch.size) of the batch; the padding lanes beyond it
// are computed from copies of pair 0 and ignored. `clipped`: F_n >= 0
// (RestitutionMode::kClipped). `cdt`: RollingModel::kCdt, whose per-pair
// torque is added to tix..tjz (roll_i, roll_j are then not written);
// otherwise roll_i, roll_j get the constant-torque magnitudes. `width` is
// PairKernelWidth() (4).
void PairKernel(PairBatch& batch, bool clipped, bool cdt, double dt, int width);

// The lanes of the kernel this CPU runs: 4 (AVX2), or 0 (none: use the
// scalar path).
int PairKernelWidth();

}  // namespace hxdem::internal
