// The study as named phases, in the manner of a physics step made of named
// stages: Fill, Settle, TagTracers, Discharge, Summarise (RunStudy at the end
// of this file calls them in order). The measurements of the discharge are
// the DischargeRecorder's (hxdem/discharge_recorder.h); they run while the
// discharge proceeds (no post-hoc reconstruction).
#include "hxdem/study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "hxdem/discharge_recorder.h"
#include "hxdem/progress_estimate.h"
#include "hxdem/simulation.h"
#include "hxdem/study_checkpoint.h"
#include "engine/src/study_internal.h"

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
    // The ETA: the steps still expected at the step rate of the last 30 s.
    rate_.Add(elapsed, p.step);
    const double rate = rate_.Rate();
    p.eta_seconds = steps_left_ >= 0 && rate > 0 ? double(steps_left_) / rate : -1.0;
    if (p.fraction >= 1.0) p.eta_seconds = 0.0;
    if (elapsed > 0) p.particle_steps_per_second = double(p.step) * p.particles / elapsed;
    if (obs_) obs_(p);
  }
  // Time steps still expected until the end of the study; < 0 unknown.
  void SetStepsLeft(double steps) { steps_left_ = steps; }
  double Elapsed() const { return Seconds(start_, Clock::now()); }

 private:
  const ProgressObserver& obs_;
  const std::atomic<bool>* stop_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = Clock::time_point::min();
  StepRate rate_;
  double steps_left_ = -1.0;
};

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
Result<double> FillLattice(const StudyConfig& c, internal::Rng& rng, Simulation& sim) {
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

SimulationOptions OptionsFor(const StudyConfig& c) {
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
  return opt;
}

// One run of the study: the state the phases share. Each phase reports its
// progress and returns a Status (kCancelled when the stop flag was raised).
// Every loop over steps offers a checkpoint after each chunk of steps, once
// the chunk's observations are done (MaybeCheckpoint); Resume puts a
// checkpoint's state back and the phase it names carries on from there.
class StudyRun {
 public:
  StudyRun(const StudyConfig& c, const ProgressObserver& observer, const std::atomic<bool>* stop,
           const StudyCheckpointing& checkpoints)
      : c_(c),
        cp_(checkpoints),
        report_(observer, stop),
        t_start_(Clock::now()),
        k_(c.time_scale),
        d_(internal::MaxDiameter(c)),
        rng_{c.seed},
        sim_(c.materials, OptionsFor(c)),
        t_ref_physical_(c.height / c.baffle_speed),
        end_(c.max_physical_time) {
    prog_.time_scale = k_;
  }

  // The jittered lattice fill below fill_height, the walls, the neighbour grid.
  Status Fill();
  // Instead of Fill: the state of checkpoint `s`; its phase is then resumed.
  Status Resume(const StudyCheckpoint& s);
  // Steps with the baffle fixed until the bed is at rest (settle criterion).
  Status Settle();
  // Tags the tracer layer and picks the tracked trajectories; makes the recorder.
  Status TagTracers();
  // Moves the baffle down until every tracer has left or the time limit,
  // observing the bed with the recorder every kCheckEvery steps.
  Status Discharge();
  // The result: the recorder's tables, the final particles, the run statistics.
  StudyResult Summarise();

 private:
  // Fraction of the whole study done, in time steps: settling ~1 s simulated
  // (a guess corrected as it goes); the discharge until its predicted end
  // (DischargeEnd: every tracer out, or max_physical_time; before a tracer
  // has left only the time limit is known). Never decreases: a later
  // predicted end holds the fraction still while the ETA grows. Also tells
  // the reporter how many steps are left, for the ETA.
  double Fraction(double physical_t, bool discharging) {
    const double settle_guess = std::min(1.0, c_.settle_max_time);
    const double settle_steps = (discharging ? settle_t_ : std::max(settle_t_, settle_guess)) / sim_.dt();
    const double discharge_steps = end_.EndTime() / k_ / sim_.dt();
    const double done = settle_t_ / sim_.dt() + physical_t / k_ / sim_.dt();
    report_.SetStepsLeft(std::max(0.0, settle_steps + discharge_steps - done));
    fraction_ = std::max(fraction_, std::min(0.99, done / (settle_steps + discharge_steps)));
    return fraction_;
  }
  // Hands a checkpoint of phase `phase` to cp_.save if cp_.due says so.
  void MaybeCheckpoint(Phase phase);
  // index_of_[id]: the particle's index now (the simulation re-sorts them).
  void Reindex() {
    const ParticleStore& p = sim_.particles();
    for (int64_t i = 0; i < n_; ++i) index_of_[p.id[i]] = static_cast<int32_t>(i);
  }

  const StudyConfig& c_;
  const StudyCheckpointing& cp_;
  Reporter report_;
  const Clock::time_point t_start_;
  const double k_;  // time scale K
  const double d_;  // largest diameter [m]
  internal::Rng rng_;
  Simulation sim_;
  const double t_ref_physical_;  // H / v_b [s]
  DischargeEnd end_;             // predicted end of the discharge
  double fraction_ = 0.0;        // the largest fraction reported so far
  Progress prog_;
  int64_t n_ = 0;
  double settle_t_ = 0.0;
  int64_t settle_steps_ = 0;
  int64_t settle_interval_steps_ = 0;  // steps into the current settle check interval
  double discharge_t0_ = -1.0;         // simulation time the discharge began; < 0: not yet
  double wall_before_ = 0.0;           // wall seconds of earlier attempts (a resumed checkpoint)
  std::vector<int32_t> index_of_;
  std::optional<DischargeRecorder> recorder_;
};

Status StudyRun::Fill() {
  prog_.phase = Phase::kFilling;
  report_.Maybe(prog_, true);
  Result<double> top = FillLattice(c_, rng_, sim_);
  if (!top.ok()) return top.status();
  const double wall_top = std::max(c_.wall_top > 0 ? c_.wall_top : 0.0, top.value() + 2.0 * d_);
  AddWalls(c_, wall_top, sim_);
  if (Status s = sim_.Prepare(); !s.ok()) return s;
  n_ = static_cast<int64_t>(sim_.particles().size());
  prog_.particles = n_;
  MaybeCheckpoint(Phase::kFilling);
  return Status::Ok();
}

void StudyRun::MaybeCheckpoint(Phase phase) {
  if (!cp_.due || !cp_.save || !cp_.due(sim_.step_count())) return;
  StudyCheckpoint s;
  s.phase = phase;
  s.sim = sim_.SaveState(rng_.state);
  s.walls = sim_.walls();
  s.settle_time = settle_t_;
  s.settle_steps = settle_steps_;
  s.settle_interval_steps = settle_interval_steps_;
  s.discharge_t0 = discharge_t0_;
  if (recorder_) {
    s.tracers = recorder_->layer();
    s.recorder = recorder_->state();
  }
  s.fraction = fraction_;
  s.end_samples = end_.samples();
  s.wall_seconds = wall_before_ + report_.Elapsed();
  cp_.save(s);
}

Status StudyRun::Resume(const StudyCheckpoint& s) {
  if (s.phase != Phase::kFilling && s.phase != Phase::kSettling && s.phase != Phase::kDischarging) {
    return Status::InvalidArgument("a checkpoint of phase " + std::to_string(static_cast<int>(s.phase)) +
                                   " cannot be resumed (only filling, settling and discharging)");
  }
  if (s.phase == Phase::kDischarging && s.tracers.ids.empty()) {
    return Status::InvalidArgument("a discharge checkpoint without its tracer layer cannot be resumed");
  }
  prog_.phase = s.phase;
  report_.Maybe(prog_, true);
  // The particles and walls of the checkpoint, prepared (time step, grid)
  // as the fill prepared them; RestoreState then puts back the lists as
  // they were at their last build, the histories, time and counters.
  sim_.particles() = s.sim.particles;
  sim_.walls() = s.walls;
  if (Status st = sim_.Prepare(); !st.ok()) return st;
  if (Status st = sim_.RestoreState(s.sim); !st.ok()) return st;
  rng_.state = s.sim.rng_state;
  n_ = static_cast<int64_t>(sim_.particles().size());
  prog_.particles = n_;
  settle_t_ = s.settle_time;
  settle_steps_ = s.settle_steps;
  settle_interval_steps_ = s.settle_interval_steps;
  discharge_t0_ = s.discharge_t0;
  fraction_ = s.fraction;
  wall_before_ = s.wall_seconds;
  index_of_.assign(n_, 0);
  for (int64_t i = 0; i < n_; ++i) {
    const int64_t id = sim_.particles().id[i];
    if (id < 0 || id >= n_) return Status::InvalidArgument("the checkpoint's particle ids are not 0..n-1");
    index_of_[id] = static_cast<int32_t>(i);
  }
  if (s.phase == Phase::kDischarging) {
    prog_.tracers_total = static_cast<int64_t>(s.tracers.ids.size());
    recorder_.emplace(c_, s.tracers, sim_.particles(), index_of_, t_ref_physical_, sim_.threads());
    if (s.recorder.exit_time.size() != s.tracers.ids.size() ||
        s.recorder.z_prev.size() != static_cast<size_t>(n_)) {
      return Status::InvalidArgument("the checkpoint's discharge record does not fit its tracers and bed");
    }
    recorder_->set_state(s.recorder);
    end_.Restore(s.end_samples, prog_.tracers_total);
  }
  return Status::Ok();
}

Status StudyRun::Settle() {
  prog_.phase = Phase::kSettling;
  report_.Maybe(prog_, true);
  const int64_t check_steps =
      std::max<int64_t>(1, static_cast<int64_t>(std::lround(c_.settle_check_interval / sim_.dt())));
  const double speed_limit = SettleSpeedLimit(c_);
  for (;;) {
    while (settle_interval_steps_ < check_steps) {
      const int64_t chunk = std::min<int64_t>(kCheckEvery, check_steps - settle_interval_steps_);
      sim_.Step(chunk);
      settle_interval_steps_ += chunk;
      settle_t_ = sim_.time();
      prog_.sim_time = settle_t_;
      prog_.step = sim_.step_count();
      prog_.fraction = Fraction(0.0, false);
      report_.Maybe(prog_);
      // The chunk is complete: a checkpoint (cp_.due may ask for one
      // because the run is being stopped) holds a consistent state.
      MaybeCheckpoint(Phase::kSettling);
      if (report_.Stopped()) return Status::Cancelled("cancelled while settling");
    }
    settle_interval_steps_ = 0;
    const double ke = sim_.KineticEnergy() / n_;
    const double vmax = sim_.MaxSpeed();
    if (ke < c_.settle_ke_per_particle && vmax < speed_limit) break;
    if (settle_t_ >= c_.settle_max_time) {
      std::ostringstream o;
      o << "the bed did not come to rest within settle_max_time = " << c_.settle_max_time
        << " s (kinetic energy " << ke << " J per particle, limit " << c_.settle_ke_per_particle
        << "; largest speed " << vmax << " m/s, limit " << speed_limit
        << "): raise settle_max_time or relax the settling thresholds";
      return Status::FailedPrecondition(o.str());
    }
  }
  settle_steps_ = sim_.step_count();
  return Status::Ok();
}

Status StudyRun::TagTracers() {
  ParticleStore& p = sim_.particles();
  index_of_.assign(n_, 0);
  Reindex();
  TracerLayer layer;
  for (int64_t id = 0; id < n_; ++id) {
    const int32_t i = index_of_[id];
    if (p.x[i][2] >= c_.tracer_z0 && p.x[i][2] <= c_.tracer_z1 && p.x[i][0] >= 0 && p.x[i][0] <= c_.width) {
      p.tags[i] |= kTagTracer;
      layer.ids.push_back(id);
      layer.x0.push_back(p.x[i][0]);
    }
  }
  if (layer.ids.empty()) {
    return Status::FailedPrecondition("no particle lies in the tracer band z in [" + std::to_string(c_.tracer_z0) +
                                      ", " + std::to_string(c_.tracer_z1) +
                                      "] m after settling: widen the band or raise fill_height");
  }
  // The tracked trajectories, evenly across the width.
  if (c_.tracked_particles > 0) {
    std::vector<size_t> order(layer.ids.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return layer.x0[a] != layer.x0[b] ? layer.x0[a] < layer.x0[b] : layer.ids[a] < layer.ids[b];
    });
    const size_t m = std::min<size_t>(c_.tracked_particles, order.size());
    for (size_t k = 0; k < m; ++k) {
      const int64_t id = layer.ids[order[(2 * k + 1) * order.size() / (2 * m)]];
      layer.tracked.push_back(id);
      p.tags[index_of_[id]] |= kTagTracked;
    }
  }
  prog_.tracers_total = static_cast<int64_t>(layer.ids.size());
  recorder_.emplace(c_, std::move(layer), p, index_of_, t_ref_physical_, sim_.threads());
  return Status::Ok();
}

Status StudyRun::Discharge() {
  prog_.phase = Phase::kDischarging;
  report_.Maybe(prog_, true);
  DischargeRecorder& rec = *recorder_;
  if (discharge_t0_ < 0) discharge_t0_ = sim_.time();  // else resumed
  const double t0 = discharge_t0_;
  sim_.SetWallVelocity(kBaffle, Vec3(0, 0, -c_.baffle_speed * k_));
  while (rec.tracers_out() < rec.tracers_total() && rec.physical_time() < c_.max_physical_time) {
    sim_.Step(kCheckEvery);
    Reindex();
    const double t = sim_.time() - t0;
    rec.Observe(sim_.particles(), index_of_, t, sim_.walls()[kBaffle].point[2]);
    prog_.sim_time = t;
    prog_.physical_time = rec.physical_time();
    prog_.step = sim_.step_count();
    prog_.tracers_out = rec.tracers_out();
    end_.Add(rec.physical_time(), rec.tracers_out(), rec.tracers_total());
    prog_.fraction = Fraction(rec.physical_time(), true);
    report_.Maybe(prog_);
    MaybeCheckpoint(Phase::kDischarging);
    if (report_.Stopped()) return Status::Cancelled("cancelled while discharging");
  }
  rec.Finish(sim_.particles(), index_of_);
  return Status::Ok();
}

StudyResult StudyRun::Summarise() {
  prog_.phase = Phase::kAnalysing;
  report_.Maybe(prog_, true);
  StudyResult out;
  recorder_->Summarise(&out);
  const ParticleStore& p = sim_.particles();
  FinalParticles& fp = out.final_state;
  for (int64_t id = 0; id < n_; ++id) {
    const int32_t i = index_of_[id];
    fp.id.push_back(id);
    fp.position.push_back(p.x[i]);
    fp.velocity.push_back(p.v[i] / k_);
    fp.radius.push_back(p.radius[i]);
    fp.tags.push_back(p.tags[i]);
  }
  RunStatistics& st = out.stats;
  st.particles = n_;
  st.steps = sim_.step_count();
  st.settle_steps = settle_steps_;
  st.discharge_steps = sim_.step_count() - settle_steps_;
  st.dt = sim_.dt();
  st.rayleigh_time = sim_.rayleigh_time();
  st.time_scale = k_;
  st.settle_time = settle_t_;
  st.discharge_physical_time = recorder_->physical_time();
  st.wall_seconds = wall_before_ + Seconds(t_start_, Clock::now());
  st.particle_steps_per_second = st.wall_seconds > 0 ? double(st.steps) * n_ / st.wall_seconds : 0.0;
  st.threads = sim_.threads();
  st.engine_version = EngineVersion();
  prog_.phase = Phase::kAnalysing;
  prog_.fraction = 1.0;
  report_.Maybe(prog_, true);
  return out;
}

}  // namespace

Result<StudyResult> RunStudy(const StudyConfig& c, const ProgressObserver& observer,
                             const std::atomic<bool>* stop) {
  return RunStudy(c, observer, stop, StudyCheckpointing{});
}

Result<StudyResult> RunStudy(const StudyConfig& c, const ProgressObserver& observer,
                             const std::atomic<bool>* stop, const StudyCheckpointing& checkpoints) {
  if (Status s = CheckStudyConfig(c); !s.ok()) return s;
  StudyRun run(c, observer, stop, checkpoints);
  const StudyCheckpoint* resume = checkpoints.resume;
  const Phase from = resume ? resume->phase : Phase::kQueued;
  if (Status s = resume ? run.Resume(*resume) : run.Fill(); !s.ok()) return s;
  if (from != Phase::kDischarging) {
    if (Status s = run.Settle(); !s.ok()) return s;
    if (Status s = run.TagTracers(); !s.ok()) return s;
  }
  if (Status s = run.Discharge(); !s.ok()) return s;
  return run.Summarise();
}

}  // namespace hxdem
