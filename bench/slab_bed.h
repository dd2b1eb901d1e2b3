// The benchmark's bed: paper-case spheres (d = 40 mm, semi-coke on steel) in a
// slab with side walls at x = 0 and x = width, a floor at z = 0 and periodic
// depth y in [0, 0.2) m. The width scales with the particle count (3.0 m for
// 12,000 spheres) so every size has the same bed height (~1.1 m settled).
#pragma once

#include <cstdint>
#include <memory>

#include "hxdem/simulation.h"
#include "hxdem/status.h"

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

// Fills and settles a slab for `simulated_s` seconds at `dt_fraction` of the
// Rayleigh time (larger than the timing dt, to make settling cheap).
Result<SettledBed> SettleSlab(const SlabSpec& spec, double simulated_s, double dt_fraction, int threads);

// A simulation of the same slab at time step `dt` [s] on `threads` threads,
// restored to `state`.
Result<std::unique_ptr<Simulation>> RestoredSlab(const SlabSpec& spec, const SimulationState& state,
                                                 double dt, int threads);

}  // namespace hxdem::bench
