#include "slab_bed.h"

#include <chrono>
#include <cmath>
#include <random>
#include <string>

#include "hxdem/material.h"
#include "hxdem/walls.h"

namespace hxdem::bench {

namespace {

constexpr double kPitch = 0.041;   // lattice spacing [m] for d = 40 mm: 1 mm gaps
constexpr double kJitter = 4e-4;   // [m] < half the gap, so no overlaps
constexpr double kSpeed = 0.05;    // initial random velocity scale [m/s]

}  // namespace

SimulationOptions SlabOptions(const SlabSpec& spec, double dt, double dt_fraction, int threads) {
  SimulationOptions o;
  o.dt = dt;
  o.dt_fraction = dt_fraction;
  o.threads = threads;
  o.box.periodic[1] = true;
  o.box.lo = Vec3(0, 0, 0);
  o.box.hi = Vec3(0, spec.depth, 0);
  return o;
}

Status FillSlab(const SlabSpec& spec, Simulation& sim) {
  if (spec.particles <= 0) return Status::InvalidArgument("particles must be > 0");
  if (!sim.particles().x.empty() || !sim.walls().empty()) {
    return Status::FailedPrecondition("FillSlab: the simulation already has particles or walls");
  }
  const double r = spec.radius, w = spec.width();
  const int nx = static_cast<int>(std::floor((w - 2 * r - kPitch / 2) / kPitch)) + 1;
  const int ny = static_cast<int>(std::floor(spec.depth / (2 * r + 2 * kJitter + 1e-3)));
  if (nx < 1 || ny < 1) {
    return Status::InvalidArgument("slab of " + std::to_string(spec.particles) + " particles is " +
                                   std::to_string(w) + " m wide: too narrow for one sphere; use more particles");
  }
  sim.walls().push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ()));
  sim.walls().push_back(Wall::Plane("left", Vec3::Zero(), Vec3::UnitX()));
  sim.walls().push_back(Wall::Plane("right", Vec3(w, 0, 0), -Vec3::UnitX()));
  const Material& coke = sim.materials().material(0);
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> jitter(-kJitter, kJitter), vel(-kSpeed, kSpeed);
  // Staggered layers (every other layer shifted by half a pitch in x) stack
  // at sqrt(3)/2 pitch: a denser start, so less falling to settle.
  const double dz = kPitch * std::sqrt(3.0) / 2.0, dy = spec.depth / ny;
  int64_t id = 0;
  for (int k = 0; id < spec.particles; ++k) {
    const double shift = (k % 2) ? kPitch / 2 : 0.0;
    const int in_row = (k % 2) ? nx - 1 : nx;
    for (int j = 0; j < ny && id < spec.particles; ++j) {
      for (int i = 0; i < std::max(in_row, 1) && id < spec.particles; ++i) {
        const Vec3 x(r + 1e-3 + shift + i * kPitch + jitter(rng), (j + 0.5) * dy + jitter(rng),
                     r + 1e-3 + k * dz + jitter(rng));
        sim.particles().Add(id++, x, r, coke.density, 0);
        sim.particles().v.back() = Vec3(vel(rng), vel(rng), vel(rng));
      }
    }
  }
  return Status::Ok();
}

Result<SettledBed> SettleSlab(const SlabSpec& spec, double simulated_s, double dt_fraction, int threads) {
  Simulation sim(MaterialTable::PaperDefaults(), SlabOptions(spec, 0.0, dt_fraction, threads));
  if (Status s = FillSlab(spec, sim); !s.ok()) return s;
  if (Status s = sim.Prepare(); !s.ok()) return s;
  SettledBed bed;
  bed.dt = sim.dt();
  bed.steps = std::llround(simulated_s / sim.dt());
  const auto t0 = std::chrono::steady_clock::now();
  sim.Step(bed.steps);
  bed.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bed.simulated_s = sim.time();
  bed.kinetic_energy = sim.KineticEnergy();
  bed.max_speed = sim.MaxSpeed();
  bed.state = sim.SaveState();
  return bed;
}

Result<std::unique_ptr<Simulation>> RestoredSlab(const SlabSpec& spec, const SimulationState& state,
                                                 double dt, int threads) {
  auto sim = std::make_unique<Simulation>(MaterialTable::PaperDefaults(), SlabOptions(spec, dt, 0.2, threads));
  if (Status s = FillSlab(spec, *sim); !s.ok()) return s;
  if (Status s = sim->Prepare(); !s.ok()) return s;
  if (Status s = sim->RestoreState(state); !s.ok()) return s;
  return sim;
}

}  // namespace hxdem::bench
