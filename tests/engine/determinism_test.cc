// Determinism: a bed of 2,400 spheres stepped with 1 and 2 OpenMP threads ends
// in bitwise-identical states, and a run saved and restored midway into a
// fresh Simulation ends bitwise-identical to the uninterrupted run (the
// Box2D/Jolt determinism contract, see STYLE.md).
//
// Bed: paper spheres (d = 40 mm) on a jittered lattice with random velocities
// (fixed seed) in a 0.8 m wide box with side walls at x = 0 and 0.8 m, a floor
// at z = 0, and periodic depth y in [0, 0.164). The lattice gaps are 1 mm and
// the velocities up to 1 m/s, so spheres collide everywhere at once while the
// bed falls and compacts for 500 steps ("settled briefly"); then 2,000 more
// steps are compared. A 48,000-sphere column of the same lattice checks the
// same on the engine's huge-page storage.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "tests/engine/engine_test_support.h"
#include "hxdem/simulation.h"
#include "hxdem/walls.h"

namespace hxdem {
namespace {

using test::ExpectBitwiseEqual;
using test::kRadius;

constexpr int kSettleSteps = 500;
constexpr int kSteps = 2000;
constexpr double kWidth = 0.8, kDepth = 0.164;  // [m]

// Paper materials plus a second, denser and rougher particle material (index
// 2) with its own pair properties against coke and steel.
MaterialTable MixedMaterials() {
  MaterialTable t = MaterialTable::PaperDefaults();
  const int b = t.Add({"semi-coke-b", 1400.0, 2e8, 0.25});
  t.SetPair(b, b, {0.8, 0.1, 0.4});
  t.SetPair(b, test::kCoke, {0.5, 0.02, 0.6});
  t.SetPair(b, test::kSteel, {0.3, 0.05, 0.5});
  return t;
}

// `mixed`: every third sphere is of MixedMaterials()'s material 2, so pairs
// of three types meet (the pair kernel's per-pair coefficients).
std::unique_ptr<Simulation> BuildBed(int threads, RollingModel rolling = RollingModel::kConstantTorque,
                                     bool scalar_kernel = false,
                                     RestitutionMode restitution = RestitutionMode::kAttractiveTail,
                                     bool mixed = false, int64_t ring_window = SimulationOptions{}.ring_window,
                                     int64_t spheres = 2400,
                                     int resort_every_rebuilds = SimulationOptions{}.resort_every_rebuilds,
                                     ThreadedStep path = SimulationOptions{}.threaded_step,
                                     double max_deferred = SimulationOptions{}.sweep_max_deferred,
                                     int64_t min_slot_bytes = SimulationOptions{}.sweep_min_slot_bytes) {
  SimulationOptions o;
  o.threads = threads;
  o.threaded_step = path;
  o.sweep_max_deferred = max_deferred;
  o.sweep_min_slot_bytes = min_slot_bytes;
  o.resort_every_rebuilds = resort_every_rebuilds;
  o.ring_window = ring_window;
  o.contact.rolling_model = rolling;
  o.contact.restitution_mode = restitution;
  o.scalar_pair_kernel = scalar_kernel;
  o.min_particles_per_thread = 1;  // use exactly `threads`
  o.box.periodic[1] = true;
  o.box.lo = Vec3(0, 0, 0);
  o.box.hi = Vec3(0, kDepth, 0);
  auto sim = std::make_unique<Simulation>(mixed ? MixedMaterials() : MaterialTable::PaperDefaults(), o);
  sim->walls().push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ()));
  sim->walls().push_back(Wall::Plane("left", Vec3::Zero(), Vec3::UnitX()));
  sim->walls().push_back(Wall::Plane("right", Vec3(kWidth, 0, 0), -Vec3::UnitX()));
  // Lattice pitch 41 mm with +-0.4 mm jitter: never overlapping.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> jitter(-4e-4, 4e-4), speed(-1.0, 1.0);
  const double pitch = 0.041;
  const int nx = static_cast<int>((kWidth - 2 * kRadius) / pitch) + 1;  // 18
  const int ny = static_cast<int>(kDepth / pitch + 1e-9);              // 4
  int64_t id = 0;
  for (int k = 0; id < spheres; ++k) {
    for (int j = 0; j < ny && id < spheres; ++j) {
      for (int i = 0; i < nx && id < spheres; ++i) {
        const Vec3 x(kRadius + 0.002 + i * pitch + jitter(rng), (j + 0.5) * (kDepth / ny) + jitter(rng),
                     kRadius + 0.002 + k * pitch + jitter(rng));
        if (mixed && id % 3 == 2) {
          sim->particles().Add(id, x, kRadius, 1400.0, 2);
        } else {
          sim->particles().Add(id, x, kRadius, test::kCokeDensity, test::kCoke);
        }
        sim->particles().v.back() = Vec3(speed(rng), speed(rng), speed(rng));
        sim->particles().w.back() = Vec3(speed(rng), speed(rng), speed(rng)) / kRadius;
        ++id;
      }
    }
  }
  return sim;
}

// BuildBed with the step of several threads chosen (SimulationOptions::threaded_step).
std::unique_ptr<Simulation> BuildPathBed(int threads, ThreadedStep path,
                                         RollingModel rolling = RollingModel::kConstantTorque,
                                         bool scalar_kernel = false,
                                         int64_t ring_window = SimulationOptions{}.ring_window,
                                         int64_t spheres = 2400,
                                         int resort_every_rebuilds = SimulationOptions{}.resort_every_rebuilds) {
  return BuildBed(threads, rolling, scalar_kernel, RestitutionMode::kAttractiveTail, false, ring_window, spheres,
                  resort_every_rebuilds, path);
}

// The reference: one thread, uninterrupted. Built once for the suite.
class DeterminismTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    reference_ = BuildBed(1).release();
    ASSERT_TRUE(reference_->Prepare().ok());
    reference_->Step(kSettleSteps);
    midway_ = new SimulationState(reference_->SaveState(7));
    reference_->Step(kSteps / 2);
    halfway_ = new SimulationState(reference_->SaveState(8));
    reference_->Step(kSteps / 2);
  }
  static void TearDownTestSuite() {
    delete reference_;
    delete midway_;
    delete halfway_;
  }
  static Simulation* reference_;
  static SimulationState* midway_;   // after settling
  static SimulationState* halfway_;  // after settling + kSteps / 2
};
Simulation* DeterminismTest::reference_ = nullptr;
SimulationState* DeterminismTest::midway_ = nullptr;
SimulationState* DeterminismTest::halfway_ = nullptr;

TEST_F(DeterminismTest, BedIsActive) {
  // Guard against a vacuous comparison: the bed must have many contacts (about
  // 1,000 at the end) and have rebuilt its lists, so history carry-over and
  // the spatial re-sort are exercised.
  const SimulationStats s = reference_->stats();
  EXPECT_GT(s.active_contacts, 600);
  EXPECT_GT(s.neighbour_builds, 40);  // 62: the re-sort (every 20 builds) ran
  EXPECT_GT(reference_->KineticEnergy(), 0.0);
  // One thread: the fused sweep, whose partner slots share a ring that wraps
  // many times a sweep (about 1,000 slots for about 8,000 listed pairs).
  EXPECT_GT(s.ring_slots, 0);
  EXPECT_LT(4 * s.ring_slots, s.pair_entries);
  EXPECT_EQ(s.far_slots, 0);
}

// The fused sweep's far slots (SimulationOptions::ring_window): pairs whose
// partner lies more than the window after the owner get slots of their own,
// summed before the partner's ring slots. Window 20: in the id order of the
// lattice (18 spheres a row, 4 rows a layer) the row neighbours (j - i = 1)
// and the next row's (18) are near, the pairs across the periodic depth
// (j - i = 54) and to the next layer (72) far, so many a sphere has both
// kinds; after the re-sort (cell order) the mix changes at every rebuild.
// Window 0: every pair far. Each, 2,500 steps in one call (rebuilds inside
// the call), must end bitwise as the reference (one thread, no far pairs),
// which TwoThreadsMatchOneThreadBitwise ties to two threads.
TEST_F(DeterminismTest, FusedSweepFarSlotsMatchRingBitwise) {
  for (int64_t window : {int64_t{20}, int64_t{0}}) {
    SCOPED_TRACE("ring window " + std::to_string(window));
    std::unique_ptr<Simulation> sim =
        BuildBed(1, RollingModel::kConstantTorque, false, RestitutionMode::kAttractiveTail, false, window);
    ASSERT_TRUE(sim->Prepare().ok());
    const SimulationStats at_start = sim->stats();
    if (window == 0) {
      EXPECT_EQ(at_start.far_slots, at_start.pair_entries);
      EXPECT_EQ(at_start.ring_slots, 0);
    } else {
      EXPECT_GT(at_start.far_slots, at_start.pair_entries / 10);
      EXPECT_LT(at_start.far_slots, at_start.pair_entries);
      EXPECT_GT(at_start.ring_slots, 0);
    }
    sim->Step(kSettleSteps + kSteps);
    ExpectBitwiseEqual(sim->particles(), reference_->particles());
    EXPECT_EQ(sim->stats().neighbour_builds, reference_->stats().neighbour_builds);
    EXPECT_EQ(sim->stats().active_contacts, reference_->stats().active_contacts);
  }
}

TEST_F(DeterminismTest, TwoThreadsMatchOneThreadBitwise) {
  std::unique_ptr<Simulation> sim = BuildBed(2);
  ASSERT_TRUE(sim->Prepare().ok());
  ASSERT_EQ(sim->threads(), 2);
  sim->Step(kSettleSteps + kSteps);
  ExpectBitwiseEqual(sim->particles(), reference_->particles());
  EXPECT_EQ(sim->stats().neighbour_builds, reference_->stats().neighbour_builds);
  EXPECT_EQ(sim->KineticEnergy(), reference_->KineticEnergy());
}

// The sweep on several threads (SimulationOptions::threaded_step kSweep:
// each thread sweeps its own range, the particles paired with an earlier
// range deferred to the synchronisation point: in the cell order, z
// slowest, a range boundary defers about one layer, 76 of the 2,400 spheres
// on 2 threads, 152 on 3; kAuto steps this small bed two-phase), on 2 threads with the
// default ring window and on 3 with a small one (many far slots besides the
// deferred particles': the periodic seam's pairs among them); 2,500 steps
// in one call (rebuilds and re-sorts inside it) end bitwise as one thread.
// The deferred spheres of a range boundary span the bed's width: the ones
// at the side walls have wall contacts.
TEST_F(DeterminismTest, SweepOnSeveralThreadsMatchesOneThreadBitwise) {
  for (const auto& [threads, window] : {std::pair<int, int64_t>{2, SimulationOptions{}.ring_window}, {3, 20}}) {
    {
      SCOPED_TRACE(std::to_string(threads) + " threads, ring window " + std::to_string(window));
      std::unique_ptr<Simulation> sim =
          BuildPathBed(threads, ThreadedStep::kSweep, RollingModel::kConstantTorque, false, window);
      ASSERT_TRUE(sim->Prepare().ok());
      ASSERT_EQ(sim->threads(), threads);
      const SimulationStats at_start = sim->stats();
      EXPECT_EQ(at_start.step_path, ThreadedStep::kSweep);
      EXPECT_GT(at_start.deferred, 0);
      EXPECT_LT(at_start.deferred, 2400);
      EXPECT_GT(at_start.ring_slots, 0);
      EXPECT_GE(at_start.far_slots, at_start.deferred);  // every deferred sphere has a pair in a far slot
      sim->Step(kSettleSteps + kSteps);
      ExpectBitwiseEqual(sim->particles(), reference_->particles());
      EXPECT_EQ(sim->stats().neighbour_builds, reference_->stats().neighbour_builds);
      EXPECT_EQ(sim->stats().active_contacts, reference_->stats().active_contacts);
      EXPECT_EQ(sim->KineticEnergy(), reference_->KineticEnergy());
      EXPECT_EQ(sim->stats().step_path, ThreadedStep::kSweep);
    }
  }
}

// kAuto's choice: this small bed's partner slots (7,000 pairs, 0.4 MB) stay
// in the cache: two-phase; without the size bound the sweep (76 deferred,
// 3 %), unless the bound on the deferred fraction is below that.
TEST(DeterminismSweepTest, AutoChoosesBySlotBytesAndDeferredFraction) {
  struct Case {
    double max_deferred;
    int64_t min_slot_bytes;
    ThreadedStep expect;
  };
  for (const Case& c : {Case{0.05, SimulationOptions{}.sweep_min_slot_bytes, ThreadedStep::kTwoPhase},
                        Case{0.05, 0, ThreadedStep::kSweep}, Case{0.01, 0, ThreadedStep::kTwoPhase}}) {
    std::unique_ptr<Simulation> sim = BuildBed(2, RollingModel::kConstantTorque, false, RestitutionMode::kAttractiveTail,
                                               false, SimulationOptions{}.ring_window, 2400,
                                               SimulationOptions{}.resort_every_rebuilds, ThreadedStep::kAuto,
                                               c.max_deferred, c.min_slot_bytes);
    ASSERT_TRUE(sim->Prepare().ok());
    SCOPED_TRACE("bounds " + std::to_string(c.max_deferred) + ", " + std::to_string(c.min_slot_bytes) + " B");
    EXPECT_EQ(sim->stats().step_path, c.expect);
    EXPECT_GT(sim->stats().deferred, 24);  // 1 %
    EXPECT_LT(sim->stats().deferred, 120);  // 5 %
  }
  // One thread always sweeps.
  std::unique_ptr<Simulation> one = BuildPathBed(1, ThreadedStep::kTwoPhase);
  ASSERT_TRUE(one->Prepare().ok());
  EXPECT_EQ(one->stats().step_path, ThreadedStep::kSweep);
  EXPECT_EQ(one->stats().deferred, 0);
}

// The two-phase step forced (kTwoPhase) on 2 threads, and kAuto (no size
// bound) with a bound on the deferred fraction that lies among the
// fractions this run's builds see (54-76 spheres: re-sorts and motion change
// them), so that the path changes between builds inside the one Step call,
// many times: both end bitwise as one thread.
TEST_F(DeterminismTest, PathSwitchingBetweenBuildsMatchesOneThreadBitwise) {
  // The deferred fractions of the builds, from a run stepped in chunks.
  std::unique_ptr<Simulation> probe = BuildPathBed(2, ThreadedStep::kTwoPhase);
  ASSERT_TRUE(probe->Prepare().ok());
  std::vector<int64_t> deferred;
  int64_t builds = -1;
  for (int s = 0; s < kSettleSteps + kSteps; s += 25) {
    if (probe->stats().neighbour_builds != builds) {
      builds = probe->stats().neighbour_builds;
      deferred.push_back(probe->stats().deferred);
    }
    EXPECT_EQ(probe->stats().step_path, ThreadedStep::kTwoPhase);
    probe->Step(25);
  }
  ExpectBitwiseEqual(probe->particles(), reference_->particles());
  std::sort(deferred.begin(), deferred.end());
  ASSERT_GE(deferred.size(), 10u);
  ASSERT_LT(deferred.front(), deferred.back()) << "the fractions do not change: no switch to test";
  const double bound = (static_cast<double>(deferred[deferred.size() / 2]) + 0.5) / 2400.0;  // about half the builds sweep
  std::unique_ptr<Simulation> sim = BuildBed(2, RollingModel::kConstantTorque, false, RestitutionMode::kAttractiveTail,
                                             false, SimulationOptions{}.ring_window, 2400,
                                             SimulationOptions{}.resort_every_rebuilds, ThreadedStep::kAuto, bound, 0);
  ASSERT_TRUE(sim->Prepare().ok());
  sim->Step(kSettleSteps + kSteps);
  ExpectBitwiseEqual(sim->particles(), reference_->particles());
  EXPECT_EQ(sim->stats().neighbour_builds, reference_->stats().neighbour_builds);
  EXPECT_EQ(sim->KineticEnergy(), reference_->KineticEnergy());
}

// Prepare's forces (AllForces) on the sweep of two threads are bitwise one
// thread's; a state restored into it (RestoreState, lists rebuilt as they
// were) resumes bitwise, contact histories included.
TEST_F(DeterminismTest, SweepOnTwoThreadsRestoresBitwise) {
  std::unique_ptr<Simulation> one = BuildBed(1), two = BuildPathBed(2, ThreadedStep::kSweep);
  ASSERT_TRUE(one->Prepare().ok());
  ASSERT_TRUE(two->Prepare().ok());
  ExpectBitwiseEqual(two->particles(), one->particles());  // f and t from AllForces
  ASSERT_TRUE(two->RestoreState(*midway_).ok());
  EXPECT_EQ(two->stats().step_path, ThreadedStep::kSweep);
  two->Step(kSteps / 2);
  const SimulationState s = two->SaveState(8);
  ExpectBitwiseEqual(s.particles, halfway_->particles);
  ASSERT_EQ(s.contacts.size(), halfway_->contacts.size());
  ASSERT_GT(s.contacts.size(), 200u);
  for (size_t k = 0; k < s.contacts.size(); ++k) {
    ASSERT_EQ(s.contacts[k].a, halfway_->contacts[k].a);
    ASSERT_EQ(s.contacts[k].b, halfway_->contacts[k].b);
    ASSERT_EQ(0, std::memcmp(&s.contacts[k].tangential, &halfway_->contacts[k].tangential, sizeof(Vec3)));
  }
  two->Step(kSteps / 2);
  ExpectBitwiseEqual(two->particles(), reference_->particles());
}

// EPSD (the scalar pair path, per-pair rolling history) and the scalar path
// of the constant-torque model on the sweep of two threads, against one thread.
TEST(DeterminismSweepTest, ScalarPathsOnTwoThreadSweepMatchOneThreadBitwise) {
  for (RollingModel model : {RollingModel::kEpsd, RollingModel::kConstantTorque}) {
    SCOPED_TRACE("rolling model " + std::to_string(static_cast<int>(model)));
    std::unique_ptr<Simulation> one = BuildBed(1, model),
                                two = BuildPathBed(2, ThreadedStep::kSweep, model, /*scalar_kernel=*/true);
    ASSERT_TRUE(one->Prepare().ok());
    ASSERT_TRUE(two->Prepare().ok());
    EXPECT_EQ(two->stats().pair_kernel_lanes, 0);
    one->Step(kSettleSteps);
    two->Step(kSettleSteps);
    ExpectBitwiseEqual(two->particles(), one->particles());
    const std::vector<ContactHistory> h1 = one->Contacts(), h2 = two->Contacts();
    ASSERT_EQ(h1.size(), h2.size());
    ASSERT_GT(h1.size(), 200u);
    for (size_t k = 0; k < h1.size(); ++k) {
      ASSERT_EQ(0, std::memcmp(&h1[k].tangential, &h2[k].tangential, sizeof(Vec3))) << "contact " << k;
      ASSERT_EQ(0, std::memcmp(&h1[k].rolling, &h2[k].rolling, sizeof(Vec3))) << "contact " << k;
    }
  }
}

// A bed large enough for the engine's huge-page storage (engine/src/huge_pages.h):
// 48,000 spheres (a 27 m column of the same lattice) list ~135,000 pairs, so
// the partner slots (56 B a pair) and the other arrays of 4 MB and more live
// in 2 MB-aligned mappings, regrown at the rebuilds, and the particle arrays'
// pages are advised after each re-sort (every 2nd rebuild here). One thread
// (the fused sweep), two on the sweep (forced; this deep column defers few)
// and two on the two-phase step (the default) end bitwise equal.
TEST(DeterminismHugePagesTest, LargeBedTwoThreadsMatchOneThreadBitwise) {
  constexpr int64_t kSpheres = 48000;
  std::unique_ptr<Simulation> one = BuildBed(1, RollingModel::kConstantTorque, false, RestitutionMode::kAttractiveTail,
                                             false, SimulationOptions{}.ring_window, kSpheres, 2);
  std::unique_ptr<Simulation> two = BuildPathBed(2, ThreadedStep::kSweep, RollingModel::kConstantTorque, false,
                                                 SimulationOptions{}.ring_window, kSpheres, 2);
  std::unique_ptr<Simulation> phased = BuildBed(2, RollingModel::kConstantTorque, false, RestitutionMode::kAttractiveTail,
                                                false, SimulationOptions{}.ring_window, kSpheres, 2);
  ASSERT_TRUE(one->Prepare().ok());
  ASSERT_TRUE(two->Prepare().ok());
  ASSERT_TRUE(phased->Prepare().ok());
  ASSERT_EQ(two->threads(), 2);
  EXPECT_GT(one->stats().pair_entries * 56, int64_t{4} << 20);  // partner slots past the threshold
  EXPECT_EQ(two->stats().step_path, ThreadedStep::kSweep);
  EXPECT_GT(two->stats().deferred, 0);
  EXPECT_LT(two->stats().deferred, kSpheres / 100);
  EXPECT_EQ(phased->stats().step_path, ThreadedStep::kTwoPhase);
  one->Step(150);
  two->Step(150);
  phased->Step(150);
  EXPECT_GE(one->stats().neighbour_builds, 3);  // rebuilds (4 here), so at least one re-sort
  EXPECT_EQ(two->stats().neighbour_builds, one->stats().neighbour_builds);
  EXPECT_EQ(two->stats().step_path, ThreadedStep::kSweep);
  ExpectBitwiseEqual(two->particles(), one->particles());
  ExpectBitwiseEqual(phased->particles(), one->particles());
  EXPECT_EQ(two->KineticEnergy(), one->KineticEnergy());
}

// The other rolling models have their own code paths (per-pair cdt and EPSD
// torques, the literal torque in the gather; cdt on the vectorised kernel
// where the CPU has AVX2, EPSD on the scalar one): each is thread-count
// independent too, on either path of two threads (the sweep forced; the
// default two-phase). Shorter runs: the colliding lattice is busiest early.
TEST(DeterminismRollingModelsTest, EveryRollingModelTwoThreadsMatchOneThreadBitwise) {
  for (RollingModel model : {RollingModel::kConstantTorqueLiteral, RollingModel::kCdt, RollingModel::kEpsd,
                             RollingModel::kNone}) {
    std::unique_ptr<Simulation> one = BuildBed(1, model), two = BuildPathBed(2, ThreadedStep::kSweep, model);
    std::unique_ptr<Simulation> phased = BuildBed(2, model);
    ASSERT_TRUE(one->Prepare().ok());
    ASSERT_TRUE(two->Prepare().ok());
    ASSERT_TRUE(phased->Prepare().ok());
    ASSERT_EQ(two->threads(), 2);
    one->Step(kSettleSteps);
    two->Step(kSettleSteps);
    phased->Step(kSettleSteps);
    SCOPED_TRACE("rolling model " + std::to_string(static_cast<int>(model)));
    ExpectBitwiseEqual(two->particles(), one->particles());
    ExpectBitwiseEqual(phased->particles(), one->particles());
    EXPECT_GT(one->stats().active_contacts, 200);  // 270-300 after 500 steps
  }
}

// The vectorised pair kernel (engine/src/pair_kernel.h) against the scalar
// path, for every model it covers and both restitution modes: bitwise equal
// states after the busy early steps (thousands of collisions, sliding and
// rolling contacts, list rebuilds), the vector path on two threads, the
// scalar one on one. On a CPU without AVX2 both runs take the scalar path and
// the test still checks thread-count independence.
TEST(DeterminismKernelTest, VectorisedPairKernelMatchesScalarPathBitwise) {
  for (RestitutionMode mode : {RestitutionMode::kAttractiveTail, RestitutionMode::kClipped}) {
    for (RollingModel model :
         {RollingModel::kConstantTorque, RollingModel::kConstantTorqueLiteral, RollingModel::kCdt,
          RollingModel::kNone}) {
      std::unique_ptr<Simulation> scalar = BuildBed(1, model, /*scalar_kernel=*/true, mode);
      std::unique_ptr<Simulation> vector = BuildBed(2, model, /*scalar_kernel=*/false, mode);
      ASSERT_TRUE(scalar->Prepare().ok());
      ASSERT_TRUE(vector->Prepare().ok());
      EXPECT_EQ(scalar->stats().pair_kernel_lanes, 0);
      if (vector->stats().pair_kernel_lanes == 0) {
        std::printf("note: this CPU has no AVX2: the vectorised kernel is not exercised\n");
      }
      scalar->Step(kSettleSteps);
      vector->Step(kSettleSteps);
      SCOPED_TRACE("rolling model " + std::to_string(static_cast<int>(model)) + ", restitution mode " +
                   std::to_string(static_cast<int>(mode)));
      ExpectBitwiseEqual(vector->particles(), scalar->particles());
      const std::vector<ContactHistory> hs = scalar->Contacts(), hv = vector->Contacts();
      ASSERT_EQ(hs.size(), hv.size());
      ASSERT_GT(hs.size(), 200u);  // sliding and sticking springs carried
      for (size_t k = 0; k < hs.size(); ++k) {
        ASSERT_EQ(0, std::memcmp(&hs[k].tangential, &hv[k].tangential, sizeof(Vec3))) << "contact " << k;
      }
      EXPECT_GT(scalar->stats().neighbour_builds, 5);
    }
  }
}

// The same with three particle pair types in the bed: the kernel then reads
// each pair's coefficients (rolling friction 0.02-0.1 among them, which cdt's
// per-pair torque uses) instead of broadcasting the one pair type's.
TEST(DeterminismKernelTest, VectorisedPairKernelMatchesScalarPathWithMixedMaterials) {
  for (RollingModel model : {RollingModel::kConstantTorque, RollingModel::kCdt}) {
    SCOPED_TRACE("rolling model " + std::to_string(static_cast<int>(model)));
    std::unique_ptr<Simulation> scalar =
        BuildBed(1, model, /*scalar_kernel=*/true, RestitutionMode::kAttractiveTail, true);
    std::unique_ptr<Simulation> vector =
        BuildBed(2, model, /*scalar_kernel=*/false, RestitutionMode::kAttractiveTail, true);
    ASSERT_TRUE(scalar->Prepare().ok());
    ASSERT_TRUE(vector->Prepare().ok());
    scalar->Step(kSettleSteps);
    vector->Step(kSettleSteps);
    ExpectBitwiseEqual(vector->particles(), scalar->particles());
    EXPECT_GT(scalar->stats().active_contacts, 200);
    // A bed of one material differs: the second material's coefficients act.
    std::unique_ptr<Simulation> plain = BuildBed(1, model, /*scalar_kernel=*/true);
    ASSERT_TRUE(plain->Prepare().ok());
    plain->Step(kSettleSteps);
    EXPECT_NE(0, std::memcmp(plain->particles().v.data(), scalar->particles().v.data(),
                             scalar->particles().size() * sizeof(Vec3)));
  }
}

// The vector path reads a 3-vector (v, w, x, a spring) as one 4-double load
// unless it is its array's last: then by gathers. A chain of 6 spheres, each
// pressed into the next and spinning, keeps the last sphere and the last
// listed pair in contact for its first 20 steps (then the overlaps have
// pushed the spheres apart), so both ways are taken in every kernel call;
// bitwise the scalar path's.
TEST(DeterminismKernelTest, VectorisedPairKernelReadsTheLastSphereAndPairAsTheScalarPath) {
  for (RollingModel model : {RollingModel::kConstantTorque, RollingModel::kCdt}) {
    SCOPED_TRACE("rolling model " + std::to_string(static_cast<int>(model)));
    auto chain = [model](bool scalar) {
      SimulationOptions o;
      o.threads = 1;
      o.contact.rolling_model = model;
      o.scalar_pair_kernel = scalar;
      o.gravity = Vec3::Zero();
      auto sim = std::make_unique<Simulation>(MaterialTable::PaperDefaults(), o);
      std::mt19937_64 rng(7);
      std::uniform_real_distribution<double> u(-0.01, 0.01);
      for (int i = 0; i < 6; ++i) {
        // 0.5 mm overlaps, a slight zigzag so the normals differ.
        sim->particles().Add(i, Vec3(i * (2 * kRadius - 5e-4), 0, (i % 2) * 2e-3), kRadius, test::kCokeDensity,
                             test::kCoke);
        sim->particles().v.back() = Vec3(u(rng), u(rng), u(rng));
        sim->particles().w.back() = Vec3(u(rng), u(rng), u(rng)) / kRadius;
      }
      return sim;
    };
    std::unique_ptr<Simulation> scalar = chain(true), vector = chain(false);
    ASSERT_TRUE(scalar->Prepare().ok());
    ASSERT_TRUE(vector->Prepare().ok());
    for (int s = 0; s < 20; ++s) {
      scalar->Step(1);
      vector->Step(1);
      ASSERT_EQ(scalar->stats().active_contacts, 5) << "step " << s;  // every pair of neighbours still pressed
      ExpectBitwiseEqual(vector->particles(), scalar->particles());
    }
    const std::vector<ContactHistory> hs = scalar->Contacts(), hv = vector->Contacts();
    ASSERT_EQ(hs.size(), 5u);
    ASSERT_EQ(hv.size(), 5u);
    for (size_t k = 0; k < hs.size(); ++k) {
      EXPECT_EQ(0, std::memcmp(&hs[k].tangential, &hv[k].tangential, sizeof(Vec3))) << "contact " << k;
    }
  }
}

TEST_F(DeterminismTest, SaveRestoreIntoFreshSimulationResumesBitwise) {
  std::unique_ptr<Simulation> sim = BuildBed(2);
  ASSERT_TRUE(sim->Prepare().ok());
  ASSERT_TRUE(sim->RestoreState(*halfway_).ok());
  EXPECT_EQ(sim->step_count(), kSettleSteps + kSteps / 2);
  sim->Step(kSteps / 2);
  ExpectBitwiseEqual(sim->particles(), reference_->particles());
  EXPECT_EQ(sim->time(), reference_->time());
  EXPECT_EQ(sim->SaveState().rng_state, 0u);
}

TEST_F(DeterminismTest, RestoredStateReproducesLaterCheckpoint) {
  // Restore the earlier checkpoint, run to the later one, and compare the
  // saved contact histories too.
  std::unique_ptr<Simulation> sim = BuildBed(1);
  ASSERT_TRUE(sim->Prepare().ok());
  ASSERT_TRUE(sim->RestoreState(*midway_).ok());
  sim->Step(kSteps / 2);
  const SimulationState s = sim->SaveState(8);
  ExpectBitwiseEqual(s.particles, halfway_->particles);
  ASSERT_EQ(s.contacts.size(), halfway_->contacts.size());
  for (size_t k = 0; k < s.contacts.size(); ++k) {
    EXPECT_EQ(s.contacts[k].a, halfway_->contacts[k].a);
    EXPECT_EQ(s.contacts[k].b, halfway_->contacts[k].b);
    EXPECT_EQ(0, std::memcmp(&s.contacts[k].tangential, &halfway_->contacts[k].tangential, sizeof(Vec3)));
  }
  EXPECT_EQ(s.builds, halfway_->builds);
}

TEST_F(DeterminismTest, RestoreIntoMismatchedSimulationIsRefused) {
  std::unique_ptr<Simulation> sim = BuildBed(1);
  sim->walls().pop_back();
  ASSERT_TRUE(sim->Prepare().ok());
  const Status st = sim->RestoreState(*midway_);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("walls"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace hxdem
