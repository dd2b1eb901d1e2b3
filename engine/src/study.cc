// The study's phases: fill, settle, tag the tracer layer, discharge; the
// analyses run while the discharge proceeds (no post-hoc reconstruction).
#include "hxdem/study.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "hxdem/analysis.h"
#include "hxdem/simulation.h"
#include "study_internal.h"

namespace hxdem {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kBaffle = 0;           // wall index of the baffle
constexpr int kCheckEvery = 10;      // steps between tracer / flux checks

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Reports progress at most every 0.2 s of wall time and polls the stop flag.
class Reporter {
 public:
  Reporter(const ProgressObserver& obs, const std::atomic<bool>* stop) : obs_(obs), stop_(stop) {}
  bool Stopped() const { return stop_ && stop_->load(std::memory_order_relaxed); }
  void Maybe(Progress p, bool force = false) {
    const auto now = Clock::now();
    if (!force && Seconds(last_, now) < 0.2) return;
    last_ = now;
    const double elapsed = Seconds(start_, now);
    if (p.fraction > 1e-3) p.eta_seconds = elapsed * (1.0 - p.fraction) / p.fraction;
    if (elapsed > 0) p.particle_steps_per_second = double(p.step) * p.particles / elapsed;
    if (obs_) obs_(p);
  }
  double Elapsed() const { return Seconds(start_, Clock::now()); }

 private:
  const ProgressObserver& obs_;
  const std::atomic<bool>* stop_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = Clock::time_point::min();
};

Status Join(const std::vector<std::string>& errors) {
  std::ostringstream o;
  o << "invalid study configuration:";
  for (const std::string& e : errors) o << "\n  " << e;
  return Status::InvalidArgument(o.str());
}

void AddWalls(const StudyConfig& c, double wall_top, Simulation& sim) {
  const double inf = std::numeric_limits<double>::infinity();
  const double bottom = c.outlet_extension > 0 ? -c.outlet_extension : -inf;
  std::vector<Wall>& w = sim.walls();
  w.push_back(Wall::Plane("baffle", Vec3(0, 0, c.baffle_z0), Vec3::UnitZ(), c.wall_material));
  Wall left = Wall::Plane("left wall", Vec3(0, 0, 0), Vec3::UnitX(), c.wall_material);
  left.lo = Vec3(-inf, -inf, bottom);
  left.hi = Vec3(inf, inf, wall_top);
  Wall right = Wall::Plane("right wall", Vec3(c.width, 0, 0), -Vec3::UnitX(), c.wall_material);
  right.lo = left.lo;
  right.hi = left.hi;
  w.push_back(left);
  w.push_back(right);
  // A lid closes the box: no particle can leave it, so the neighbour grid
  // stays bounded even if a settling particle bounces high.
  w.push_back(Wall::Plane("lid", Vec3(0, 0, wall_top), -Vec3::UnitZ(), c.wall_material));
  if (!c.periodic_depth) {
    Wall front = Wall::Plane("front wall", Vec3(0, 0, 0), Vec3::UnitY(), c.wall_material);
    Wall back = Wall::Plane("back wall", Vec3(0, c.depth, 0), -Vec3::UnitY(), c.wall_material);
    front.lo = back.lo = left.lo;
    front.hi = back.hi = left.hi;
    w.push_back(front);
    w.push_back(back);
  }
  for (size_t k = 0; k < c.tubes.size(); ++k) {
    w.push_back(Wall::CylinderY("tube " + std::to_string(k), c.tubes[k].x, c.tubes[k].z,
                                c.tubes[k].radius, c.wall_material));
  }
}

// Jittered lattice fill of the storage area, reproducible from the seed: as
// many particles as FillCount says.
// Returns the top of the lattice.
Result<double> Fill(const StudyConfig& c, internal::Rng& rng, Simulation& sim) {
  const double dmax = internal::MaxDiameter(c);
  const double s = 1.05 * dmax;
  const int nx = static_cast<int>(std::floor(c.width / s));
  const int ny = static_cast<int>(std::floor(c.depth / s));
  if (nx < 1 || ny < 1) {
    return Status::InvalidArgument("the bed (width " + std::to_string(c.width) + " m, depth " +
                                   std::to_string(c.depth) + " m) is too small for one particle");
  }
  const double sx = c.width / nx, sy = c.depth / ny;
  const int64_t target = FillCount(c);
  if (target > c.max_particles) {
    return Status::InvalidArgument("the fill would make " + std::to_string(target) +
                                   " particles; the limit (max_particles) is " +
                                   std::to_string(c.max_particles) +
                                   ": reduce width, depth or fill height, or raise the limit");
  }
  if (target < 1) return Status::InvalidArgument("the bed is too small for one particle");
  // Cumulative size distribution.
  std::vector<double> cdf;
  double acc = 0.0;
  for (const SizeClass& k : c.sizes) cdf.push_back(acc += k.number_fraction);
  const double jitter = 0.02 * dmax;
  const Material& mat = c.materials.material(c.particle_material);
  int64_t placed = 0;
  double z = c.baffle_z0 + 0.5 * s;
  for (int layer = 0; placed < target; ++layer, z += s) {
    if (layer > 100000) return Status::Internal("fill did not converge");
    for (int j = 0; j < ny && placed < target; ++j) {
      for (int i = 0; i < nx && placed < target; ++i) {
        const double u = rng.Uniform() * acc;
        size_t k = 0;
        while (k + 1 < cdf.size() && u >= cdf[k]) ++k;
        const double r = 0.5 * c.sizes[k].diameter;
        const Vec3 p((i + 0.5) * sx + jitter * (2 * rng.Uniform() - 1),
                     (j + 0.5) * sy + jitter * (2 * rng.Uniform() - 1), z);
        bool clear = true;
        for (const TubeSpec& t : c.tubes) {
          clear &= std::hypot(p[0] - t.x, p[2] - t.z) > t.radius + r + jitter;
        }
        if (!clear) continue;
        sim.particles().Add(placed, p, r, mat.density, c.particle_material);
        ++placed;
      }
    }
  }
  return z + s;
}

std::vector<double> AutomaticBins(const StudyConfig& c) {
  const double d = internal::MaxDiameter(c);
  const int n = std::max(1, static_cast<int>(std::floor(c.width / std::max(2.0 * d, c.width / 30.0))));
  std::vector<double> e;
  for (int k = 0; k <= n; ++k) e.push_back(c.width * k / n);
  return e;
}

}  // namespace

Result<StudyResult> RunStudy(const StudyConfig& c, const ProgressObserver& observer,
                             const std::atomic<bool>* stop) {
  if (std::vector<std::string> errors = CheckStudyConfig(c); !errors.empty()) return Join(errors);
  Reporter report(observer, stop);
  const auto t_start = Clock::now();
  const double K = c.time_scale;
  const double d = internal::MaxDiameter(c);
  internal::Rng rng{c.seed};

  SimulationOptions opt;
  opt.dt = c.dt;
  opt.dt_fraction = c.dt_fraction;
  opt.force_dt = c.force_dt;
  opt.threads = c.threads;
  opt.contact = c.contact;
  if (c.periodic_depth) {
    opt.box.periodic[1] = true;
    opt.box.lo = Vec3(0, 0, 0);
    opt.box.hi = Vec3(0, c.depth, 0);
  }
  Simulation sim(c.materials, opt);

  // Phase 1: fill.
  Progress prog;
  prog.phase = Phase::kFilling;
  report.Maybe(prog, true);
  Result<double> top = Fill(c, rng, sim);
  if (!top.ok()) return top.status();
  const double wall_top = std::max(c.wall_top > 0 ? c.wall_top : 0.0, top.value() + 2.0 * d);
  AddWalls(c, wall_top, sim);
  if (Status s = sim.Prepare(); !s.ok()) return s;
  const int64_t n = static_cast<int64_t>(sim.particles().size());
  prog.particles = n;

  // Expected work, for the fraction done: settling ~1 s simulated (a guess
  // corrected as it goes), discharge over the reference time H / v_b.
  const double t_ref_physical = c.height / c.baffle_speed;
  const double settle_guess = std::min(1.0, c.settle_max_time);
  auto fraction = [&](double settle_t, double physical_t, bool discharging) {
    const double settle_steps = (discharging ? settle_t : std::max(settle_t, settle_guess)) / sim.dt();
    const double discharge_steps = t_ref_physical / K / sim.dt();
    const double done = settle_t / sim.dt() + physical_t / K / sim.dt();
    return std::min(0.99, done / (settle_steps + discharge_steps));
  };

  // Phase 2: settle with the baffle fixed.
  prog.phase = Phase::kSettling;
  report.Maybe(prog, true);
  const int64_t check_steps =
      std::max<int64_t>(1, static_cast<int64_t>(std::lround(c.settle_check_interval / sim.dt())));
  const double speed_limit = c.settle_speed_fraction * c.baffle_speed * K;
  double settle_t = 0.0;
  for (;;) {
    for (int64_t k = 0; k < check_steps; k += kCheckEvery) {
      sim.Step(std::min<int64_t>(kCheckEvery, check_steps - k));
      if (report.Stopped()) return Status::Cancelled("cancelled while settling");
      settle_t = sim.time();
      prog.sim_time = settle_t;
      prog.step = sim.step_count();
      prog.fraction = fraction(settle_t, 0.0, false);
      report.Maybe(prog);
    }
    const double ke = sim.KineticEnergy() / n;
    const double vmax = sim.MaxSpeed();
    if (ke < c.settle_ke_per_particle && vmax < speed_limit) break;
    if (settle_t >= c.settle_max_time) {
      std::ostringstream o;
      o << "the bed did not come to rest within settle_max_time = " << c.settle_max_time
        << " s (kinetic energy " << ke << " J per particle, limit " << c.settle_ke_per_particle
        << "; largest speed " << vmax << " m/s, limit " << speed_limit
        << "): raise settle_max_time or relax the settling thresholds";
      return Status::FailedPrecondition(o.str());
    }
  }
  const int64_t settle_steps = sim.step_count();

  // Phase 3: tag the tracer layer, and pick the tracked trajectories evenly across the width.
  ParticleStore& p = sim.particles();
  std::vector<int64_t> tracer_ids;
  std::vector<double> tracer_x0;
  std::vector<int32_t> index_of(n);
  auto reindex = [&]() {
    for (int64_t i = 0; i < n; ++i) index_of[p.id[i]] = static_cast<int32_t>(i);
  };
  reindex();
  for (int64_t id = 0; id < n; ++id) {
    const int32_t i = index_of[id];
    if (p.x[i][2] >= c.tracer_z0 && p.x[i][2] <= c.tracer_z1 && p.x[i][0] >= 0 && p.x[i][0] <= c.width) {
      p.tags[i] |= kTagTracer;
      tracer_ids.push_back(id);
      tracer_x0.push_back(p.x[i][0]);
    }
  }
  if (tracer_ids.empty()) {
    return Status::FailedPrecondition("no particle lies in the tracer band z in [" + std::to_string(c.tracer_z0) +
                                      ", " + std::to_string(c.tracer_z1) +
                                      "] m after settling: widen the band or raise fill_height");
  }
  std::vector<int64_t> tracked;
  if (c.tracked_particles > 0) {
    std::vector<size_t> order(tracer_ids.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return tracer_x0[a] != tracer_x0[b] ? tracer_x0[a] < tracer_x0[b] : tracer_ids[a] < tracer_ids[b];
    });
    const size_t m = std::min<size_t>(c.tracked_particles, order.size());
    for (size_t k = 0; k < m; ++k) {
      const int64_t id = tracer_ids[order[(2 * k + 1) * order.size() / (2 * m)]];
      tracked.push_back(id);
      p.tags[index_of[id]] |= kTagTracked;
    }
  }
  prog.tracers_total = static_cast<int64_t>(tracer_ids.size());

  // Analyses.
  const double fz1 = c.field_z1 > c.field_z0 ? c.field_z1 : c.height;
  const int fnx = std::max(1, static_cast<int>(std::lround(c.width / c.field_dx)));
  const int fnz = std::max(1, static_cast<int>(std::lround((fz1 - c.field_z0) / c.field_dz)));
  FieldAccumulator field(fnx, fnz, 0.0, c.field_z0, c.width / fnx, (fz1 - c.field_z0) / fnz, c.depth);
  AreaAccumulator regions(c.regions, c.depth);
  AreaAccumulator voids(c.voidage_areas, c.depth);
  field.set_threads(sim.threads());
  regions.set_threads(sim.threads());
  voids.set_threads(sim.threads());
  std::vector<double> planes = c.flux_planes_z;
  if (planes.empty()) planes = {0.0, 0.25 * c.height, 0.5 * c.height, 0.75 * c.height};
  FluxCounter flux(planes);
  std::vector<double> baffle_layer;  // solid fraction just above the baffle, per sample
  std::vector<double> patterns = c.pattern_times_physical;
  if (patterns.empty()) {
    for (double f : {0.0, 0.25, 0.5, 0.75, 1.0}) patterns.push_back(f * t_ref_physical);
  }
  std::sort(patterns.begin(), patterns.end());
  size_t next_pattern = 0;

  StudyResult out;
  std::vector<double> exit_time(tracer_ids.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> z_prev(n), z_now(n), volume(n);
  for (int64_t id = 0; id < n; ++id) {
    const int32_t i = index_of[id];
    z_prev[id] = p.x[i][2];
    volume[id] = 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
  }
  std::vector<Trajectory> traj(tracked.size());
  for (size_t k = 0; k < tracked.size(); ++k) traj[k].id = tracked[k];

  auto record_pattern = [&](double physical) {
    PatternSnapshot snap;
    snap.physical_time = physical;
    for (int64_t id : tracer_ids) {
      snap.ids.push_back(id);
      snap.positions.push_back(p.x[index_of[id]]);
    }
    out.patterns.push_back(std::move(snap));
  };

  // Phase 4: discharge.
  prog.phase = Phase::kDischarging;
  report.Maybe(prog, true);
  const double t0 = sim.time();
  sim.SetWallVelocity(kBaffle, Vec3(0, 0, -c.baffle_speed * K));
  const double sample_dt = c.sample_interval_physical / K;
  const double avg_t0 = c.average_start_fraction * t_ref_physical;
  const double avg_t1 = c.average_end_fraction * t_ref_physical;
  double next_sample = 0.0, flux_time = 0.0, t_prev = 0.0;
  int64_t out_count = 0;
  double physical = 0.0;
  while (out_count < static_cast<int64_t>(tracer_ids.size()) && physical < c.max_physical_time) {
    sim.Step(kCheckEvery);
    if (report.Stopped()) return Status::Cancelled("cancelled while discharging");
    reindex();
    const double t = sim.time() - t0;
    physical = t * K;
    // Tracers crossing the outlet z = 0, time interpolated between checks.
    for (size_t k = 0; k < tracer_ids.size(); ++k) {
      if (!std::isnan(exit_time[k])) continue;
      const int32_t i = index_of[tracer_ids[k]];
      const double z = p.x[i][2], zp = z_prev[tracer_ids[k]];
      if (z < 0.0) {
        const double f = zp > z ? zp / (zp - z) : 1.0;
        exit_time[k] = (t_prev + f * (t - t_prev)) * K;
        p.tags[i] |= kTagLeft;
        ++out_count;
      }
    }
    for (int64_t id = 0; id < n; ++id) z_now[id] = p.x[index_of[id]][2];
    const bool averaging = physical >= avg_t0 && physical <= avg_t1;
    if (averaging) {
      flux.Crossings(z_prev, z_now, volume);
      flux_time += (t - t_prev) * K;
    }
    z_prev.swap(z_now);
    t_prev = t;
    while (next_pattern < patterns.size() && physical >= patterns[next_pattern]) {
      record_pattern(physical);
      ++next_pattern;
    }
    if (t >= next_sample) {
      next_sample += sample_dt;
      for (Trajectory& tr : traj) {
        tr.physical_time.push_back(physical);
        tr.positions.push_back(p.x[index_of[tr.id]]);
      }
      if (averaging) {
        field.Sample(p, 1.0 / K);
        regions.Sample(p, 1.0 / K);
        voids.Sample(p, 1.0 / K);
        const double zb = sim.walls()[kBaffle].point[2];
        const Rect layer{0.0, c.width, zb + 2.0 * d, zb + 6.0 * d};
        double v = 0.0;
        for (int64_t i = 0; i < n; ++i) v += SphereRectVolume(p.x[i], p.radius[i], layer);
        baffle_layer.push_back(v / (c.width * 4.0 * d * c.depth));
      }
    }
    prog.sim_time = t;
    prog.physical_time = physical;
    prog.step = sim.step_count();
    prog.tracers_out = out_count;
    prog.fraction = fraction(settle_t, physical, true);
    report.Maybe(prog);
  }
  if (next_pattern < patterns.size() || out.patterns.empty() ||
      out.patterns.back().physical_time < physical) {
    record_pattern(physical);
  }

  // Phase 5: analyses.
  prog.phase = Phase::kAnalysing;
  report.Maybe(prog, true);
  out.tracers_total = static_cast<int64_t>(tracer_ids.size());
  out.tracers_out = out_count;
  double sum = 0.0;
  for (double e : exit_time) sum += std::isnan(e) ? 0.0 : e;
  out.mean_residence_time = out_count > 0 ? sum / out_count : std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 0; k < tracer_ids.size(); ++k) {
    out.tracers.push_back({tracer_ids[k], tracer_x0[k], exit_time[k], exit_time[k] / out.mean_residence_time});
  }
  const std::vector<double> edges = c.rt_bin_edges.size() >= 2 ? c.rt_bin_edges : AutomaticBins(c);
  out.rt_profile = RtProfile(out.tracers, edges, c.rt_bin_edges.size() >= 2 ? c.rt_bin_labels
                                                                          : std::vector<std::string>{});
  out.field = field.Finish(c.slow_cell_threshold);
  out.regions = regions.Velocities();
  out.voidages = voids.Voidages();
  double phi_b = 0.0;
  for (double f : baffle_layer) phi_b += f;
  phi_b = baffle_layer.empty() ? 0.0 : phi_b / baffle_layer.size();
  const double expected = c.baffle_speed * c.width * c.depth * phi_b;
  for (size_t k = 0; k < planes.size(); ++k) {
    FluxCheck fc;
    fc.z = planes[k];
    fc.measured = flux_time > 0 ? flux.volume()[k] / flux_time : 0.0;
    fc.expected = expected;
    fc.relative_error = expected > 0 ? fc.measured / expected - 1.0 : 0.0;
    out.flux.push_back(fc);
  }
  out.trajectories = std::move(traj);
  FinalParticles& fp = out.final_state;
  for (int64_t id = 0; id < n; ++id) {
    const int32_t i = index_of[id];
    fp.id.push_back(id);
    fp.position.push_back(p.x[i]);
    fp.velocity.push_back(p.v[i] / K);
    fp.radius.push_back(p.radius[i]);
    fp.tags.push_back(p.tags[i]);
  }
  RunStatistics& st = out.stats;
  st.particles = n;
  st.steps = sim.step_count();
  st.settle_steps = settle_steps;
  st.discharge_steps = sim.step_count() - settle_steps;
  st.dt = sim.dt();
  st.rayleigh_time = sim.rayleigh_time();
  st.time_scale = K;
  st.settle_time = settle_t;
  st.discharge_physical_time = physical;
  st.wall_seconds = Seconds(t_start, Clock::now());
  st.particle_steps_per_second = st.wall_seconds > 0 ? double(st.steps) * n / st.wall_seconds : 0.0;
  st.threads = sim.threads();
  st.engine_version = EngineVersion();
  prog.phase = Phase::kAnalysing;
  prog.fraction = 1.0;
  report.Maybe(prog, true);
  return out;
}

}  // namespace hxdem
