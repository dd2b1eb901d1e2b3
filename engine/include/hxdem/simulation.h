// The DEM simulation: particles, walls, contact laws, neighbour search and the
// velocity-Verlet integrator.
//
// One step, in named stages (see Simulation::Step):
//   1. IntegrateFirstHalf   v += a dt/2, w += alpha dt/2, x += v dt; walls move
//   2. UpdateNeighbours     rebuild the Verlet list if any particle moved more
//                           than skin/2 since the last build (history carried
//                           over): RebuildDue, Rebuild
//   3. PairForces           Hertz-Mindlin (+ rolling) per listed pair (the
//                           touching ones 4 at a time where the CPU has
//                           AVX2); the owner's side summed per
//                           particle, the partner's side into its slot
//   4. GatherAndWallForces  per particle: its sums and slots in list order,
//                           then its particle-wall contacts. Fixed order, no
//                           atomics: results are bitwise identical for any
//                           thread count (and either kernel)
//   5. second half kick     v += a dt/2, w += alpha dt/2, fused into stage 4's
//                           loop (it needs only the particle's own force), as
//                           is the next step's stage 1 for the same particle
// Two synchronisation points a step (after 4+1, after 3), one parallel region
// a Step() call; threads take blocks of particles and sleep when they wait
// (engine/src/work_team.h), so a core taken by another program costs little.
// On one thread the step is one sweep instead: each block's stage 3, then at
// once its stages 4, 5 and the next step's 1 (the same sums, bitwise). On
// several threads too if asked (each thread sweeps its own range, one
// synchronisation point a step; see SimulationOptions::threaded_step).
//
// Thread safety: a Simulation is used by one thread at a time; it uses OpenMP
// internally.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "hxdem/common/status.h"
#include "hxdem/contact_options.h"
#include "hxdem/material.h"
#include "hxdem/particles.h"
#include "hxdem/vec.h"
#include "hxdem/walls.h"

namespace hxdem {

// How several threads step (results are bitwise the same for each):
//   kSweep     each thread sweeps its own contiguous range of particles as
//              one thread does (Simulation::StepSweep); the particles paired
//              with an earlier range ("deferred") are gathered in the one
//              synchronisation point a step
//   kTwoPhase  all pair forces, then all gathers, two synchronisation points a
//              step, blocks shared dynamically (a core taken by another
//              program costs little). The default
//   kAuto      kSweep where the two-phase step's partner slots (56 B a
//              listed pair) would be at least sweep_min_slot_bytes (they
//              then stream from memory between its phases; below, they stay
//              in the cache and the dynamic blocks keep a loaded core's
//              speed) and the deferred particles are at most
//              sweep_max_deferred of all; else kTwoPhase. Chosen at every
//              list build
// The sweep is opt-in: on the 2-core development machine (bench/README.md,
// 21 Dec 2026) it was no faster than the two-phase step at 312,000 spheres,
// 15-18 % slower with one core taken by another program, and its static
// ranges stall a whole step on a starved thread (a run at nice 19 beside a
// busy program at nice 0: 57 s for what took 1.7 s).
enum class ThreadedStep { kAuto, kSweep, kTwoPhase };

struct SimulationOptions {
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  // [m/s^2]
  double dt = 0.0;               // time step [s]; 0: dt_fraction x Rayleigh time
  double dt_fraction = 0.2;      // of the smallest particle Rayleigh time
  bool force_dt = false;         // accept a dt above the Rayleigh time
  double skin = 0.0;             // Verlet skin [m]; 0: 0.1 x smallest diameter
  int resort_every_rebuilds = 20;  // spatial re-sort period (0: never)
  int threads = 0;               // OpenMP threads; 0: all cores
  // Below this many particles per thread, fewer threads are used: fork/join
  // and barriers cost more than they save on small systems, and far more
  // when the machine is oversubscribed. Results do not depend on it.
  int min_particles_per_thread = 1000;
  // Use the scalar pair kernel even where the vectorised one (AVX2,
  // engine/src/pair_kernel.h) would run. Results are bitwise the same either
  // way; this exists to check that (determinism_test).
  bool scalar_pair_kernel = false;
  // On one thread (the fused sweep) a pair whose partner lies more than this
  // many particles after its owner in the particle order (a periodic seam)
  // gets a partner slot of its own; the others share a ring of slots that
  // stays in the cache (engine/src/simulation_impl.h). Results are bitwise
  // the same for any value (0 or less: every pair its own slot); tests set
  // it small to exercise both kinds.
  int64_t ring_window = int64_t{1} << 16;
  ThreadedStep threaded_step = ThreadedStep::kTwoPhase;  // several threads only; one thread always sweeps
  double sweep_max_deferred = 0.05;  // kAuto's bounds (see ThreadedStep)
  int64_t sweep_min_slot_bytes = int64_t{16} << 20;
  ContactOptions contact;
  PeriodicBox box;
};

// One contact's history, in a form independent of particle order: the spring
// vectors are oriented for the force on the particle with the smaller id (for
// walls, on the particle).
struct ContactHistory {
  int64_t a = 0;  // smaller particle id
  int64_t b = 0;  // larger particle id, or -(wall index + 1) for a wall contact
  Vec3 tangential = Vec3::Zero();  // tangential spring displacement [m]
  Vec3 rolling = Vec3::Zero();     // EPSD rolling spring torque [N m]
};

// Complete state of a simulation as plain data: restoring it into a
// Simulation built with the same options, materials and walls continues the
// run bitwise identically.
struct SimulationState {
  ParticleStore particles;
  std::vector<Vec3> x_at_build;  // positions at the last neighbour-list build
  std::vector<ContactHistory> contacts;
  std::vector<Vec3> wall_points;  // current point of each wall (moving walls)
  std::vector<Vec3> wall_points_at_build;
  std::vector<Vec3> wall_velocities;
  double time = 0.0;
  int64_t step = 0;
  int64_t builds = 0;
  uint64_t rng_state = 0;  // the caller's random stream, carried along
};

// Counters for benchmarks and progress.
struct SimulationStats {
  int64_t steps = 0;
  int64_t neighbour_builds = 0;
  int64_t pair_entries = 0;    // Verlet-list entries (pairs within cutoff + skin)
  int64_t active_contacts = 0; // pairs overlapping at the last pair stage
  // The step of the last list build: kSweep (one thread always) or
  // kTwoPhase (see ThreadedStep), and the particles the sweep on this many
  // threads defers (paired with an earlier thread's range; 0 on one thread),
  // whether it runs or not.
  ThreadedStep step_path = ThreadedStep::kSweep;
  int64_t deferred = 0;
  // Partner-side result slots: in the sweep's rings (one a thread; two-phase:
  // one a listed pair), and of its far pairs (see SimulationOptions::ring_window;
  // every pair of a deferred particle).
  int64_t ring_slots = 0;
  int64_t far_slots = 0;
  size_t bytes = 0;            // engine memory held for particles and lists
  int pair_kernel_lanes = 0;   // lanes of the vectorised pair kernel in use; 0: the scalar path
};

class Simulation {
 public:
  Simulation(MaterialTable materials, SimulationOptions options);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  ParticleStore& particles() { return particles_; }
  const ParticleStore& particles() const { return particles_; }
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const MaterialTable& materials() const { return materials_; }
  const SimulationOptions& options() const { return options_; }

  // Call after adding particles and walls (and after changing either): checks
  // the setup, resolves the time step and builds the neighbour list.
  // Fails with a message naming the problem, e.g. a dt above the Rayleigh time.
  Status Prepare();

  // Advances n steps. REQUIRES: Prepare() succeeded.
  void Step(int64_t n = 1);

  double time() const { return time_; }
  int64_t step_count() const { return step_; }
  double dt() const { return dt_; }
  double rayleigh_time() const { return rayleigh_; }
  int threads() const { return threads_; }
  SimulationStats stats() const;

  // Sets a wall's prescribed velocity (e.g. start the baffle).
  void SetWallVelocity(int wall, const Vec3& v) { walls_[wall].velocity = v; }

  // Total kinetic energy (translational + rotational) [J] and the largest
  // particle speed [m/s]. Deterministic (fixed-order reduction).
  double KineticEnergy() const;
  double MaxSpeed() const;
  // The angular velocity of particle i that the next force evaluation will
  // use: velocity Verlet's half-step spin w + t dt / (2 I). particles().w is
  // the end-of-step spin; a contact law acts on this one (rolling tests).
  Vec3 HalfStepSpin(size_t i) const;

  SimulationState SaveState(uint64_t rng_state = 0) const;
  // REQUIRES: same materials, options and wall list as the saving simulation.
  Status RestoreState(const SimulationState& s);

  // Current contact histories (for tests and checkpoints).
  std::vector<ContactHistory> Contacts() const;
  // Forces the neighbour list to be rebuilt before the next force evaluation.
  void RequestRebuild() { force_rebuild_ = true; }

 private:
  struct Impl;
  // The stages, each on a range of particles [begin, end) (a block of the
  // step's work; see Step in simulation.cc for how blocks and threads meet).
  // Returns the largest squared displacement since the last build.
  double IntegrateFirstHalf(int64_t begin, int64_t end);
  // Step's two paths (simulation.cc), each from `s` completed steps (`drifted`:
  // step s's first half done) to nsteps or to a list rebuild, which it runs.
  void StepSweep(int64_t nsteps, int64_t& s, bool& drifted);
  void StepTwoPhase(int64_t nsteps, int64_t& s, bool& drifted);
  // The sweep of range r of particles on thread `thread` (pairs, then the
  // gathers of its particles that are not deferred), and the deferred
  // particles' gathers; each returns the largest squared displacement.
  double SweepRange(int r, int thread, bool kick, bool drift);
  double GatherDeferred(bool kick, bool drift);
  void MoveWalls();
  bool RebuildDue(double max_displacement2) const;
  void Rebuild();
  // The lists from the positions at the build, every history zero; then
  // the histories of `history` carried over by particle ids.
  void BuildLists(std::vector<ContactHistory> history);
  void NewLists();  // BuildLists without the histories
  // After NewLists in Rebuild: the histories of the replaced lists carried
  // over by index; order[new index] = old index (empty: unchanged).
  void CarryHistory(const std::vector<int32_t>& order);
  // The pairs owned by particles [begin, end), on thread `thread`'s kernel
  // scratch; in the sweep their owner sums go to range r's block scratch.
  void PairForces(int64_t begin, int64_t end, int thread, int r = 0);
  void PairForcesBatched(int64_t begin, int64_t end, int thread, int r);  // the vectorised path
  // Sums forces and torques; with `kick`, the second half kick; with `drift`
  // also the next step's first half (IntegrateFirstHalf) for the same
  // particles, and returns its largest squared displacement (else 0). With
  // `drift` the particles' f and t are left as they were (the next gather
  // writes them; without `drift` they hold the forces just summed).
  // In the sweep: range r's ring and block scratch, or (deferred >= 0) the
  // deferred owner sums from entry `deferred` on. REQUIRES: kick if drift.
  double GatherAndWallForces(int64_t begin, int64_t end, bool kick, bool drift, int r = 0, int64_t deferred = -1);
  void AllForces();  // PairForces + GatherAndWallForces over all particles, no kick
  void WrapPeriodic();

  MaterialTable materials_;
  SimulationOptions options_;
  ParticleStore particles_;
  std::vector<Wall> walls_;
  std::unique_ptr<Impl> impl_;
  double time_ = 0.0;
  int64_t step_ = 0;
  int64_t builds_ = 0;
  int threads_ = 1;  // resolved in Prepare()
  double dt_ = 0.0;
  double rayleigh_ = 0.0;
  bool prepared_ = false;
  bool force_rebuild_ = false;
};

}  // namespace hxdem
