// Simulation::Impl: the neighbour lists, per-contact data and step-loop
// state behind hxdem::Simulation (internal to the engine). simulation.cc
// steps with it; simulation_lists.cc builds and rebuilds the lists and
// carries the contact histories across builds.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hxdem/simulation.h"
#include "engine/src/contact_hertz_mindlin.h"
#include "engine/src/huge_pages.h"
#include "engine/src/neighbor_list.h"
#include "engine/src/pair_kernel.h"
#include "engine/src/work_team.h"

namespace hxdem {

namespace internal {
// Particles per block of work in the step loop: small enough that a thread
// preempted by another process holds back little, large enough that taking a
// block (one atomic increment) costs nothing (~100 particles x ~100 ns); and
// on one thread the fused sweep's owner sums of a block (kStepBlock x 56 B)
// stay in the L1 cache between its pair stage and its gather.
inline constexpr int64_t kStepBlock = 128;
// How many blocks ahead PairForces prefetches the particles a block's pair
// stage reaches first (Impl::block_front): 1, 2 and 4 measured the same at
// 312,000 spheres (bench/README.md, 25 Dec 2026); 2 leaves room for a slower
// memory. Only for beds of kPrefetchMinParticles or more: up to 96,000
// spheres (~34 MB of arrays) the cost per particle-step did not rise with
// size there, and on beds that live in the cache the prefetch cost 1.5-2 %
// (the 12k bed of vs_liggghts.sh) to a quarter (hxdem-bench's own 5k-20k
// beds on 2 threads) against the build before it.
inline constexpr int64_t kPrefetchBlocks = 2;
inline constexpr int64_t kPrefetchMinParticles = 65536;
}  // namespace internal

// Lists and per-contact data. Design note: contact history is stored with the
// Verlet-list entry (one slot per listed pair), and carried across rebuilds by
// particle ids (ContactHistory), so it survives re-sorting and periodic wraps.
// The arrays sized by particles or pairs are HugeVectors: a large bed's get
// 2 MB pages (huge_pages.h).
struct Simulation::Impl {
  internal::Periodicity per;
  internal::CellGrid grid;
  internal::PairList pairs;
  internal::HugeVector<Vec3> pair_xi;     // tangential spring, oriented for the owner
  internal::HugeVector<Vec3> pair_mr;     // EPSD rolling torque on the owner (empty unless EPSD)
  // This step's pair results, as the gather sums them. The owner's side is
  // summed by the pair loop itself (it visits an owner's pairs in pair order):
  // owner_sum (see `fused` below). The partner's side is written to the
  // partner's reverse-index slot, pair_partner[rev_pos[k]] (one scattered
  // write instead of a scattered read per pair: a store does not stall the
  // loop as a load does), so the gather reads contiguous runs. Skipping the
  // zero results of pairs apart changes no sum: a sum that starts at +0 is
  // never -0, and x + 0 = x for every other x.
  // In the sweep (`fused`: one thread, or several where
  // SimulationOptions::threaded_step asks for it; see Simulation::StepSweep) each block's pair stage is followed at once by its
  // gather, and owner_sum is one block's scratch (kStepBlock entries) a range
  // (owner_begin the block's first particle); else one entry per particle
  // (owner_begin 0). The partner slots' layout differs too (ring_size below).
  internal::HugeVector<internal::PairSide> owner_sum;
  internal::HugeVector<internal::PairSide> pair_partner;
  // The partner slots' layout. Two-phase step: one slot a listed pair,
  // rev_pos and rev_start as BuildPairList made them (ring_size the pair
  // count). The sweep: range r of particles, [range_begin[r],
  // range_begin[r+1]) (block-aligned, one a thread), is swept by one thread
  // in block order; a slot is live only from its owner's block to its
  // partner's, so the slots of near pairs (partner and owner in one range,
  // j - i up to SimulationOptions::ring_window) share range r's ring:
  // ring_len[r] slots from pair_partner + ring_base[r] (the longest live span
  // of that range's sweep, computed at the build: a few MB that stay in the
  // cache, not 56 B a listed pair streamed from memory); the rings total
  // ring_size. The slots of far pairs (periodic seams, and every pair whose
  // partner is deferred, below) follow them, one each. Partner j's far
  // slots are pair_partner[ring_size + far_start[j] .. ring_size +
  // far_start[j+1]), then its near ones: near index q in [near_start[j],
  // near_start[j+1]) is ring slot (q - ring_q0[r]) mod ring_len[r], both in
  // pair order (far owners precede near ones): the sums of the two-phase
  // gather, in its order. rev_pos[k] is pair k's slot in pair_partner. The
  // gather zeroes the ring slots it reads, so a slot whose pair is apart (and
  // skipped: pair_touching) holds zero, as one of its own would. (A ring no
  // shorter than its near slots is their one slot each.)
  int64_t ring_size = 0;
  internal::HugeVector<int32_t> far_start, near_start;
  std::vector<int64_t> range_begin, ring_base, ring_len, ring_q0;
  // Deferred particles (several ranges): those with an owner in an earlier
  // range. The earlier range's pair stage reads their x, v and w, so their
  // own range's sweep leaves them alone after their pair stage: their owner
  // sums go to deferred_sum (in particle order), and their gathers (kick,
  // drift, walls) run after every range's sweep (GatherDeferred).
  // deferred_flag per particle, block_deferred[b]: deferred particles in
  // blocks < b (empty when there are none).
  internal::HugeVector<uint8_t> deferred_flag;
  std::vector<int32_t> block_deferred;
  internal::HugeVector<internal::PairSide> deferred_sum;
  int64_t deferred = 0;  // the count the sweep defers on this team (also when it steps two-phase)
  // internal::BlockFronts of the pair list for blocks of kStepBlock: the
  // particles whose x, v and w block b's pair stage reads first. PairForces
  // prefetches block b + kPrefetchBlocks's range while at block b. Empty
  // (no prefetch) below kPrefetchMinParticles.
  std::vector<int32_t> block_front;
  // After BuildPairList: chooses the step (SimulationOptions::threaded_step),
  // then the above, pair_partner and deferred_sum sized.
  void LayOutSlots(int64_t n, int64_t window, int threads, const SimulationOptions& options);
  // 0: the pair is apart and its results and history are already zero, so a
  // pair that stays apart costs one byte read a step instead of three
  // scattered zero writes. 1: touching now, or unknown (after a build).
  internal::HugeVector<uint8_t> pair_touching;
  internal::HugeVector<int32_t> wall_start;  // particle-wall list, CSR by particle
  internal::HugeVector<int32_t> wall_id;
  internal::HugeVector<Vec3> wall_xi;
  internal::HugeVector<Vec3> wall_mr;
  // The lists of the build before the last (start, partner, histories),
  // kept for their buffers: Rebuild swaps them with the current lists and
  // carries each contact's history from the replaced lists by particle index
  // (CarryHistory), without collecting, sorting and searching Contacts().
  internal::HugeVector<int32_t> prev_start, prev_j, prev_wall_start, prev_wall_id;
  internal::HugeVector<Vec3> prev_xi, prev_mr, prev_wall_xi, prev_wall_mr;
  // Per thread: the wall candidates of its block of particles (BuildLists).
  std::vector<std::vector<int32_t>> wall_part;
  internal::HugeVector<Vec3> x_build;        // positions at the last build
  std::vector<Vec3> wall_point_build;
  std::vector<internal::ContactCoeffs> coeffs;  // [material a * kMax + material b]
  double skin = 0;
  double rmax = 0;
  // The step loop's team (work_team.h), sized in Prepare.
  std::unique_ptr<internal::TeamBarrier> barrier;
  std::unique_ptr<internal::BlockQueue> queue;
  struct alignas(64) PerThread {
    double max2 = 0.0;  // largest squared displacement of the blocks this thread ran
    internal::PairBatch batch;  // the vectorised pair kernel's scratch
  };
  std::vector<PerThread> per_thread;
  bool fused = false;  // the sweep (one thread, or the team's ranges): set by LayOutSlots
  int kernel_width = 0;  // lanes of the vectorised pair kernel; 0: the scalar path
  // The material of every particle when they all share one (one pair type:
  // the kernel broadcasts its coefficients), else -1. Set by BuildLists.
  int uniform_material = -1;
  // Whether every particle has the same radius and mass (bitwise), as in the
  // benchmark bed and the paper case: the kernel then takes a pair's
  // effective radius and mass from `same_r_eff` and `same_m_eff`, computed
  // once with the operations the pair loop makes per pair (the same bits),
  // and reads no r_j or 1/m. Set by NewLists.
  bool same_spheres = false;
  double same_r_eff = 0.0, same_m_eff = 0.0;
};

}  // namespace hxdem
