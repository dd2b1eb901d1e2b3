#include "bench/slab_bed.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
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
bool scalar_pair_kernel = false;
ThreadedStep threaded_step = SimulationOptions{}.threaded_step;

}  // namespace

void UseScalarPairKernel(bool scalar) { scalar_pair_kernel = scalar; }
void UseThreadedStep(ThreadedStep step) { threaded_step = step; }

SimulationOptions SlabOptions(const SlabSpec& spec, double dt, double dt_fraction, int threads) {
  SimulationOptions o;
  o.dt = dt;
  o.dt_fraction = dt_fraction;
  o.threads = threads;
  o.scalar_pair_kernel = scalar_pair_kernel;
  o.threaded_step = threaded_step;
  o.box.periodic[1] = true;
  o.box.lo = Vec3(0, 0, 0);
  o.box.hi = Vec3(0, spec.depth, 0);
  o.skin = 0.2 * spec.radius;  // 4 mm, the engine's default, stated: bench/liggghts/common.in uses it too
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

Status SettleToRest(Simulation& sim, const RestCriterion& rest, SettledBed& bed) {
  bed.dt = sim.dt();
  const int64_t chunk = std::max<int64_t>(1, std::llround(rest.check_every_s / sim.dt()));
  const double n = static_cast<double>(sim.particles().size());
  const double t_start = sim.time();
  const int64_t steps_start = sim.step_count();
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    sim.Step(chunk);
    bed.kinetic_energy = sim.KineticEnergy();
    bed.max_speed = sim.MaxSpeed();
    if (bed.max_speed < rest.max_speed && bed.kinetic_energy < rest.kinetic_energy_per_particle * n) break;
    if (sim.time() - t_start >= rest.max_simulated_s) {
      char msg[256];
      std::snprintf(msg, sizeof msg,
                    "bed still moving after %.2f s simulated (max speed %.3g m/s, KE %.3g J; at rest means "
                    "< %.3g m/s and < %.3g J): raise --settle-max",
                    sim.time() - t_start, bed.max_speed, bed.kinetic_energy, rest.max_speed,
                    rest.kinetic_energy_per_particle * n);
      return Status::FailedPrecondition(msg);
    }
  }
  bed.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bed.steps = sim.step_count() - steps_start;
  bed.simulated_s = sim.time() - t_start;
  bed.state = sim.SaveState();
  return Status::Ok();
}

Result<SettledBed> SettleSlab(const SlabSpec& spec, const RestCriterion& rest, double dt_fraction, int threads) {
  Simulation sim(MaterialTable::PaperDefaults(), SlabOptions(spec, 0.0, dt_fraction, threads));
  if (Status s = FillSlab(spec, sim); !s.ok()) return s;
  if (Status s = sim.Prepare(); !s.ok()) return s;
  SettledBed bed;
  if (Status s = SettleToRest(sim, rest, bed); !s.ok()) return s;
  return bed;
}

namespace {

// The walls FillSlab adds, as a state carries them.
void SetWalls(const SlabSpec& spec, SimulationState& s) {
  const size_t walls = 3;  // floor, left, right (FillSlab)
  s.wall_points = {Vec3::Zero(), Vec3::Zero(), Vec3(spec.width(), 0, 0)};
  s.wall_points_at_build = s.wall_points;
  s.wall_velocities.assign(walls, Vec3::Zero());
}

}  // namespace

Result<SimulationState> StateFromSpheres(const SlabSpec& spec, const std::vector<Sphere>& spheres) {
  if (static_cast<int64_t>(spheres.size()) != spec.particles) {
    return Status::InvalidArgument("bed has " + std::to_string(spheres.size()) + " spheres, the slab expects " +
                                   std::to_string(spec.particles));
  }
  const Material& coke = MaterialTable::PaperDefaults().material(0);
  SimulationState s;
  for (const Sphere& b : spheres) {
    const double r = b.radius;
    if (!(r > 0.0) || !(b.x[0] >= r * 0.5 && b.x[0] <= spec.width() - r * 0.5) || !(b.x[2] >= r * 0.5) ||
        !(b.x[1] >= -r && b.x[1] <= spec.depth + r)) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    "sphere %lld at (%g, %g, %g) m, radius %g m, is not inside the %.3f m x %.3f m slab "
                    "(x in [0, width], periodic y in [0, depth), z >= 0): is the bed for this slab?",
                    static_cast<long long>(b.id), b.x[0], b.x[1], b.x[2], r, spec.width(), spec.depth);
      return Status::InvalidArgument(msg);
    }
    s.particles.Add(b.id, b.x, r, coke.density, 0);
  }
  s.x_at_build = s.particles.x;
  SetWalls(spec, s);
  return s;
}

Result<SimulationState> TileAlongDepth(const SlabSpec& tile, const SimulationState& state, int copies,
                                       SlabSpec* out) {
  if (copies < 1) return Status::InvalidArgument("copies must be >= 1");
  const ParticleStore& p = state.particles;
  const int64_t n = static_cast<int64_t>(p.size());
  if (n != tile.particles) return Status::InvalidArgument("the state does not hold the tile's spheres");
  int64_t max_id = 0;
  for (int64_t id : p.id) max_id = std::max(max_id, id);
  const int64_t stride = max_id + 1;  // id of copy c = id + c * stride
  std::vector<double> y_of(static_cast<size_t>(stride), 0.0);
  for (int64_t i = 0; i < n; ++i) y_of[p.id[i]] = p.x[i][1];
  SimulationState s;
  for (int c = 0; c < copies; ++c) {
    for (int64_t i = 0; i < n; ++i) {
      Vec3 x = p.x[i];
      x[1] += c * tile.depth;
      s.particles.Add(p.id[i] + c * stride, x, p.radius[i], 1.0, p.material[i]);
      ParticleStore& q = s.particles;
      q.inv_mass.back() = p.inv_mass[i];
      q.inv_inertia.back() = p.inv_inertia[i];
      q.v.back() = p.v[i];
      q.w.back() = p.w[i];
      q.f.back() = p.f[i];
      q.t.back() = p.t[i];
      q.tags.back() = p.tags[i];
    }
  }
  for (const ContactHistory& h : state.contacts) {
    for (int c = 0; c < copies; ++c) {
      ContactHistory k = h;
      k.a = h.a + c * stride;
      if (h.b < 0) {  // a wall contact: the same wall
        s.contacts.push_back(k);
        continue;
      }
      // A pair across the tile's periodic boundary joins this copy's sphere
      // near y = depth to the next copy's sphere near y = 0 (and back).
      int cb = c;
      const double dy = y_of[h.a] - y_of[h.b];
      if (dy > 0.5 * tile.depth) cb = (c + 1) % copies;
      if (dy < -0.5 * tile.depth) cb = (c + copies - 1) % copies;
      const int64_t a = h.a + c * stride, b = h.b + cb * stride;
      k.a = std::min(a, b);
      k.b = std::max(a, b);
      if (a > b) {  // histories are oriented for the smaller id
        k.tangential = -h.tangential;
        k.rolling = -h.rolling;
      }
      s.contacts.push_back(k);
    }
  }
  *out = tile;
  out->particles = n * copies;
  out->depth = tile.depth * copies;
  out->width_per_particle = tile.width_per_particle / copies;
  s.x_at_build = s.particles.x;
  SetWalls(*out, s);
  return s;
}

namespace {

Result<std::unique_ptr<Simulation>> Restored(const SlabSpec& spec, const SimulationState& state, double dt,
                                             int threads, RollingModel rolling, int resort_every_rebuilds) {
  SimulationOptions o = SlabOptions(spec, dt, 0.2, threads);
  o.contact.rolling_model = rolling;
  o.resort_every_rebuilds = resort_every_rebuilds;
  auto sim = std::make_unique<Simulation>(MaterialTable::PaperDefaults(), o);
  if (Status s = FillSlab(spec, *sim); !s.ok()) return s;
  if (Status s = sim->Prepare(); !s.ok()) return s;
  if (Status s = sim->RestoreState(state); !s.ok()) return s;
  return sim;
}

}  // namespace

Result<std::unique_ptr<Simulation>> RestoredSlab(const SlabSpec& spec, const SimulationState& state,
                                                 double dt, int threads, RollingModel rolling) {
  return Restored(spec, state, dt, threads, rolling, SimulationOptions().resort_every_rebuilds);
}

Result<SimulationState> ResortedLikeARun(const SlabSpec& spec, const SimulationState& state, double dt, int threads,
                                         RollingModel rolling) {
  Result<std::unique_ptr<Simulation>> made = Restored(spec, state, dt, threads, rolling, 1);
  if (!made.ok()) return made.status();
  Simulation& sim = *made.value();
  const int64_t builds = sim.stats().neighbour_builds;
  sim.RequestRebuild();
  sim.Step(1);
  if (sim.stats().neighbour_builds != builds + 1) {
    return Status::Internal("re-sorting the bed: the forced rebuild did not happen");
  }
  return sim.SaveState();
}

}  // namespace hxdem::bench
