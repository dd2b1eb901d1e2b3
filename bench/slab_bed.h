// The benchmark's bed: paper-case spheres (d = 40 mm, semi-coke on steel) in a
// slab with side walls at x = 0 and x = width, a floor at z = 0 and periodic
// depth y in [0, 0.2) m. The width scales with the particle count (3.0 m for
// 12,000 spheres) so every size has the same bed height (~1.1 m settled).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hxdem/common/status.h"
#include "hxdem/simulation.h"

namespace hxdem::bench {

struct SlabSpec {
  int64_t particles = 12000;
  double radius = 0.02;                  // [m]
  double depth = 0.2;                    // periodic y length [m]
  double width_per_particle = 3.0 / 12000;  // [m]; width = particles x this
  uint64_t seed = 1;                     // lattice jitter and initial velocities
  double width() const { return static_cast<double>(particles) * width_per_particle; }
};

// Options for the slab: gravity, Hertz-Mindlin with history, constant-torque
// rolling friction (the defaults), the periodic depth, and the time step:
// `dt` [s] if > 0, else `dt_fraction` of the Rayleigh time.
SimulationOptions SlabOptions(const SlabSpec& spec, double dt, double dt_fraction, int threads);

// Process-wide: the benchmark's simulations use the scalar pair kernel
// (--scalar-kernel).
void UseScalarPairKernel(bool scalar);
// SimulationOptions::threaded_step of every bed made from here on (--step).
void UseThreadedStep(ThreadedStep step);

// Adds the three walls and fills the slab on a jittered, staggered lattice
// (pitch 41 mm, at most +-0.4 mm jitter: no initial overlaps) with small
// random velocities. REQUIRES: `sim` has no particles or walls yet.
Status FillSlab(const SlabSpec& spec, Simulation& sim);

struct SettledBed {
  SimulationState state;    // the bed after settling
  int64_t steps = 0;        // settling steps taken
  double simulated_s = 0;   // settling time simulated [s]
  double wall_s = 0;        // wall-clock time it took [s]
  double kinetic_energy = 0;  // at the end [J]
  double max_speed = 0;       // at the end [m/s]
  double dt = 0;              // settling time step [s]
};

// When a bed counts as at rest: every sphere slower than `max_speed` and the
// kinetic energy (translation + rotation) below `kinetic_energy_per_particle`
// times the sphere count.
struct RestCriterion {
  double max_speed = 0.01;                   // [m/s]
  double kinetic_energy_per_particle = 1e-7;  // [J]: ~2 mm/s rms for a 40 mm coke sphere
  double check_every_s = 0.05;               // simulated time between checks [s]
  double max_simulated_s = 4.0;              // give up (FailedPrecondition) after this [s]
};

// Fills a slab and steps it at `dt_fraction` of the Rayleigh time (larger than
// the timing dt, to make settling cheap) until it is at rest.
Result<SettledBed> SettleSlab(const SlabSpec& spec, const RestCriterion& rest, double dt_fraction, int threads);

// Steps `sim` until it meets `rest`; fills `bed` (steps, time, wall time, KE,
// max speed, state). Fails if the bed is still moving after rest.max_simulated_s.
Status SettleToRest(Simulation& sim, const RestCriterion& rest, SettledBed& bed);

// The state of a slab holding `spheres` at rest, without contact history
// (a bed read from a file). Checks every sphere lies inside the slab of `spec`
// (spec.particles must equal the sphere count).
struct Sphere {
  int64_t id = 0;
  Vec3 x = Vec3::Zero();
  double radius = 0;
};
Result<SimulationState> StateFromSpheres(const SlabSpec& spec, const std::vector<Sphere>& spheres);

// `copies` copies of a settled periodic slab side by side along the periodic
// depth: the same width, `copies` times the depth and sphere count. Ids,
// positions and contact histories are replicated (a contact across the tile's
// periodic boundary joins neighbouring copies), so the tiled bed carries the
// same forces as the tile and is at rest too. Returns the tiled spec in `out`.
Result<SimulationState> TileAlongDepth(const SlabSpec& tile, const SimulationState& state, int copies,
                                       SlabSpec* out);

// A simulation of the same slab at time step `dt` [s] on `threads` threads,
// with rolling model `rolling`, restored to `state`.
Result<std::unique_ptr<Simulation>> RestoredSlab(const SlabSpec& spec, const SimulationState& state,
                                                 double dt, int threads, RollingModel rolling);

// `state` with its spheres in the order a run's periodic re-sort gives them
// (SimulationOptions::resort_every_rebuilds: the engine's cell order), not
// the order they were made in (a bed at rest never rebuilds, so it is never
// re-sorted): one forced rebuild of a simulation that re-sorts at every
// build, one step of `dt` (a bed at rest moves by nothing measurable), and
// its state. Contacts and their histories are kept.
Result<SimulationState> ResortedLikeARun(const SlabSpec& spec, const SimulationState& state, double dt, int threads,
                                         RollingModel rolling);

}  // namespace hxdem::bench
