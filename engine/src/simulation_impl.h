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
  // owner_sum[i - owner_begin] (see `fused` below). The partner's side is written to the
  // partner's reverse-index slot, pair_partner[rev_pos[k]] (one scattered
  // write instead of a scattered read per pair: a store does not stall the
  // loop as a load does), so the gather reads contiguous runs. Skipping the
  // zero results of pairs apart changes no sum: a sum that starts at +0 is
  // never -0, and x + 0 = x for every other x.
  // On one thread (`fused`) the step is one sweep, each block's pair stage
  // followed at once by its gather (Simulation::StepFused), and owner_sum is
  // that block's scratch (kStepBlock entries, owner_begin the block's first
  // particle); otherwise one entry per particle (owner_begin 0). The partner
  // slots' layout differs too (ring_size below).
  internal::HugeVector<internal::PairSide> owner_sum;
  internal::HugeVector<internal::PairSide> pair_partner;
  // The partner slots' layout. Several threads (two-phase step): one slot a
  // listed pair, rev_pos and rev_start as BuildPairList made them (ring_size
  // the pair count). One thread (fused sweep): a slot is live only from its
  // owner's block to its partner's, so the slots of near pairs (j - i up to
  // SimulationOptions::ring_window) share a ring of ring_size slots (the
  // longest live span of the sweep, computed at the build: a few MB that
  // stay in the cache, not 56 B a listed pair streamed from memory), and
  // those of far pairs (periodic seams) follow it, one each. Partner j's far
  // slots are pair_partner[ring_size + far_start[j] .. ring_size +
  // far_start[j+1]), then its near ones pair_partner[q mod ring_size] for q
  // in [near_start[j], near_start[j+1]), both in pair order (far owners
  // precede near ones): the sums of the two-phase gather, in its order.
  // rev_pos[k] is pair k's slot in pair_partner. The gather zeroes the ring
  // slots it reads, so a slot whose pair is apart (and skipped:
  // pair_touching) holds zero, as one of its own would. (A ring no shorter
  // than the near slots is their one slot each.)
  int64_t ring_size = 0;
  internal::HugeVector<int32_t> far_start, near_start;
  void LayOutSlots(int64_t n, int64_t window);  // after BuildPairList: the above, pair_partner sized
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
  bool fused = false;  // one thread: the one-sweep step (set in Prepare)
  int kernel_width = 0;  // lanes of the vectorised pair kernel; 0: the scalar path
  // The material of every particle when they all share one (one pair type:
  // the kernel broadcasts its coefficients), else -1. Set by BuildLists.
  int uniform_material = -1;
};

}  // namespace hxdem
