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
#include <numbers>
#include <optional>
#include <sstream>
#include <string>

#include "hxdem/common/bed_formulas.h"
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

// The fill's count (FillCount), refused above max_particles or below 1.
Result<int64_t> CheckedFillCount(const StudyConfig& c) {
  const int64_t target = FillCount(c);
  if (target > c.max_particles) {
    return Status::InvalidArgument("the fill would make " + std::to_string(target) +
                                   " particles; the limit (max_particles) is " +
                                   std::to_string(c.max_particles) +
                                   ": reduce width, depth or fill height, or raise the limit");
  }
  if (target < 1) return Status::InvalidArgument("the bed is too small for one particle");
  return target;
}

// Draws a size class by number fraction: one uniform number a sphere.
class SizePicker {
 public:
  explicit SizePicker(const std::vector<SizeClass>& sizes) : sizes_(sizes) {
    for (const SizeClass& k : sizes) cdf_.push_back(acc_ += k.number_fraction);
  }
  double Radius(internal::Rng& rng) const {
    const double u = rng.Uniform() * acc_;
    size_t k = 0;
    while (k + 1 < cdf_.size() && u >= cdf_[k]) ++k;
    return 0.5 * sizes_[k].diameter;
  }

 private:
  const std::vector<SizeClass>& sizes_;
  std::vector<double> cdf_;  // cumulative number fractions
  double acc_ = 0.0;
};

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
  Result<int64_t> count = CheckedFillCount(c);
  if (!count.ok()) return count.status();
  const int64_t target = count.value();
  const SizePicker sizes(c.sizes);
  const double jitter = 0.02 * dmax;
  const Material& mat = c.materials.material(c.particle_material);
  int64_t placed = 0;
  double z = c.baffle_z0 + 0.5 * s;
  for (int layer = 0; placed < target; ++layer, z += s) {
    if (layer > 100000) return Status::Internal("fill did not converge");
    for (int j = 0; j < ny && placed < target; ++j) {
      for (int i = 0; i < nx && placed < target; ++i) {
        const double r = sizes.Radius(rng);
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

// Area [m^2] of a circle of radius R whose part below z = zc + h lies
// there (h clipped to [-R, R]): R^2 (pi - acos(h/R)) + h sqrt(R^2 - h^2).
double CircleAreaBelow(double radius, double h) {
  const double u = std::clamp(h, -radius, radius);
  return radius * radius * (std::numbers::pi - std::acos(u / radius)) + u * std::sqrt(radius * radius - u * u);
}

// One batch of a pour: spheres at random, non-overlapping positions in the
// layer z in [z0, z1] (random sequential addition: each sphere takes the
// first of up to kAttempts uniform draws that overlaps neither a tube, a
// side wall nor a sphere of the batch; the bed lies below z0). Stops early
// when a sphere finds no place. Positions and radii are appended to *x, *r.
void PourLayer(const StudyConfig& c, double z0, double z1, int64_t want, const SizePicker& sizes,
               internal::Rng& rng, std::vector<Vec3>* x, std::vector<double>* r) {
  constexpr int kAttempts = 200;
  const double d = internal::MaxDiameter(c);
  // A grid of cells at least d wide: a sphere meets only the 3 x 3 x 3 cells around its own.
  const int nx = std::max(1, static_cast<int>(std::floor(c.width / d)));
  const int ny = std::max(1, static_cast<int>(std::floor(c.depth / d)));
  const int nz = std::max(1, static_cast<int>(std::floor((z1 - z0) / d)));
  const double cx = c.width / nx, cy = c.depth / ny, cz = (z1 - z0) / nz;
  std::vector<std::vector<int32_t>> cells(static_cast<size_t>(nx) * ny * nz);
  auto cell_of = [&](const Vec3& p, int* i, int* j, int* k) {
    *i = std::clamp(static_cast<int>(p[0] / cx), 0, nx - 1);
    *j = std::clamp(static_cast<int>(p[1] / cy), 0, ny - 1);
    *k = std::clamp(static_cast<int>((p[2] - z0) / cz), 0, nz - 1);
  };
  const size_t first = x->size();
  for (int64_t m = 0; m < want; ++m) {
    bool placed = false;
    for (int a = 0; a < kAttempts && !placed; ++a) {
      const double ri = sizes.Radius(rng);
      const double y_lo = c.periodic_depth ? 0.0 : ri, y_span = c.periodic_depth ? c.depth : c.depth - 2 * ri;
      const Vec3 p(ri + (c.width - 2 * ri) * rng.Uniform(), y_lo + y_span * rng.Uniform(),
                   z0 + ri + (z1 - z0 - 2 * ri) * rng.Uniform());
      bool clear = true;
      for (const TubeSpec& t : c.tubes) clear &= std::hypot(p[0] - t.x, p[2] - t.z) >= t.radius + ri;
      int i, j, k;
      cell_of(p, &i, &j, &k);
      // Along a periodic depth of fewer than 3 cells every cell is a neighbour (once).
      const bool all_y = c.periodic_depth && ny < 3;
      for (int dk = -1; dk <= 1 && clear; ++dk) {
        for (int dj = all_y ? 0 : -1; dj <= (all_y ? ny - 1 : 1) && clear; ++dj) {
          int jj = all_y ? dj : j + dj;
          if (c.periodic_depth) jj = (jj + ny) % ny;
          for (int di = -1; di <= 1 && clear; ++di) {
            const int ii = i + di, kk = k + dk;
            if (ii < 0 || ii >= nx || jj < 0 || jj >= ny || kk < 0 || kk >= nz) continue;
            for (int32_t q : cells[(static_cast<size_t>(kk) * ny + jj) * nx + ii]) {
              Vec3 dx = p - (*x)[first + q];
              if (c.periodic_depth) dx[1] -= c.depth * std::round(dx[1] / c.depth);
              clear &= dx.norm() >= ri + (*r)[first + q];
            }
          }
        }
      }
      if (!clear) continue;
      cells[(static_cast<size_t>(k) * ny + j) * nx + i].push_back(static_cast<int32_t>(x->size() - first));
      x->push_back(p);
      r->push_back(ri);
      placed = true;
    }
    if (!placed) return;
  }
}

SimulationOptions OptionsFor(const StudyConfig& c) {
  SimulationOptions opt;
  opt.dt = c.dt;
  opt.dt_fraction = c.dt_fraction;
  opt.force_dt = c.force_dt;
  opt.threads = c.threads;
  opt.contact = c.contact;
  if (c.fill_mode == FillMode::kPoured && c.dt == 0.0) {
    // A pour's first batches need not hold every size class: the step and
    // the skin come from the smallest class of the case, not of the
    // particles present, so they stay the same from batch to batch.
    const Material& m = c.materials.material(c.particle_material);
    double r_min = 0.0;
    for (const SizeClass& k : c.sizes) {
      if (k.number_fraction > 0 && (r_min == 0.0 || 0.5 * k.diameter < r_min)) r_min = 0.5 * k.diameter;
    }
    if (r_min > 0.0) {
      opt.dt = c.dt_fraction * RayleighTime(m, r_min);
      opt.skin = 0.2 * r_min;  // Simulation's default skin for that radius
    }
  }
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
    if (c.fill_mode == FillMode::kPoured) {
      wall_top_ = c.wall_top > 0 ? c.wall_top : bed::PourWallTop(c.baffle_z0, c.fill_height, d_);
      bed::MeanSphereVolume mean;
      for (const SizeClass& k : c.sizes) mean.Add(k.diameter, k.number_fraction);
      mean_volume_ = mean.value();
      pour_estimate_ = bed::PourTimeEstimate(FillCount(c), c.width, c.depth, d_, mean_volume_, c.pour_speed);
    }
  }

  // The jittered lattice fill below fill_height, or a pour's first batch;
  // the walls, the neighbour grid.
  Status Fill();
  // A poured fill: the batches after the first, until FillCount particles
  // are in (from a checkpoint: from where it stopped). Nothing for a lattice.
  Status Pour();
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
    const double settle_guess = std::min(1.0, c_.settle_max_time) + pour_estimate_;
    const double settle_steps = (discharging ? settle_t_ : std::max(settle_t_, settle_guess)) / sim_.dt();
    const double discharge_steps = end_.EndTime() / k_ / sim_.dt();
    const double done = settle_t_ / sim_.dt() + physical_t / k_ / sim_.dt();
    report_.SetStepsLeft(std::max(0.0, settle_steps + discharge_steps - done));
    fraction_ = std::max(fraction_, std::min(0.99, done / (settle_steps + discharge_steps)));
    return fraction_;
  }
  // A pour's next batch (PourLayer above the highest particle), in the
  // simulation: before the first Prepare directly, later through the
  // simulation's state (SaveState, the new spheres appended, RestoreState),
  // which keeps every contact history, force and list of the bed exactly.
  Status InsertBatch();
  // After Prepare: a pour's batch period in steps.
  void SetPourPeriod() {
    pour_period_steps_ = std::max<int64_t>(
        1, static_cast<int64_t>(std::ceil(bed::PourBatchPeriod(d_, c_.pour_speed) / sim_.dt())));
  }
  // Hands a checkpoint of phase `phase` to cp_.save if cp_.due says so.
  void MaybeCheckpoint(Phase phase);
  // After each chunk of steps of every loop: the progress reported, a
  // checkpoint offered (the chunk and its observations are complete, so it
  // holds a consistent state; cp_.due may ask for one because the run is
  // being stopped), then the stop flag read: kCancelled "cancelled while
  // <doing>" once it is raised.
  Status EndOfChunk(Phase phase, const char* doing) {
    report_.Maybe(prog_);
    MaybeCheckpoint(phase);
    if (report_.Stopped()) return Status::Cancelled(std::string("cancelled while ") + doing);
    return Status::Ok();
  }
  // EndOfChunk for the pour and the settle, which share one clock: the
  // simulated time so far is settle_t_, and the fraction counts no discharge.
  Status EndOfSettleChunk(Phase phase, const char* doing) {
    settle_t_ = sim_.time();
    prog_.sim_time = settle_t_;
    prog_.step = sim_.step_count();
    prog_.fraction = Fraction(0.0, false);
    return EndOfChunk(phase, doing);
  }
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
  double settle_t_ = 0.0;               // simulated time so far, until the bed is at rest
  double fill_t_ = 0.0;                 // simulated time the pour ended (lattice: 0)
  int64_t target_ = 0;                  // FillCount
  double wall_top_ = 0.0;               // poured: the lid
  double mean_volume_ = 0.0;            // poured: mean sphere volume [m^3]
  double pour_estimate_ = 0.0;          // poured: bed::PourTimeEstimate [s]
  int64_t pour_period_steps_ = 1;       // poured: steps between two batches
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
  if (c_.fill_mode == FillMode::kPoured) {
    Result<int64_t> count = CheckedFillCount(c_);
    if (!count.ok()) return count.status();
    target_ = count.value();
    if (Status s = InsertBatch(); !s.ok()) return s;
    AddWalls(c_, wall_top_, sim_);
    if (Status s = sim_.Prepare(); !s.ok()) return s;
    SetPourPeriod();
    MaybeCheckpoint(Phase::kFilling);
    return Status::Ok();
  }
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

Status StudyRun::InsertBatch() {
  const ParticleStore& p = sim_.particles();
  double top = c_.baffle_z0;
  for (size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x[i][2] + p.radius[i]);
  const double z0 = top + bed::kPourGapDiameters * d_;
  const double z1 = z0 + bed::kPourLayerDiameters * d_;
  if (z1 > wall_top_) {
    std::ostringstream o;
    o << "the pour's insertion layer (z " << z0 << " to " << z1 << " m, above the highest particle at " << top
      << " m) reached the lid at z = " << wall_top_ << " m with " << n_ << " of " << target_
      << " particles in: the bed is looser than the walls leave room for; raise wall_top (0: automatic) "
         "or lower fill_height";
    return Status::FailedPrecondition(o.str());
  }
  // The layer's cross-section less the tubes' part of it, per unit height.
  double tube_area = 0.0;
  for (const TubeSpec& t : c_.tubes) {
    tube_area += CircleAreaBelow(t.radius, z1 - t.z) - CircleAreaBelow(t.radius, z0 - t.z);
  }
  const double layer_area = c_.depth * (c_.width - tube_area / (z1 - z0));
  const int64_t want = std::min(target_ - n_, bed::PourBatchSize(layer_area, d_, mean_volume_));
  std::vector<Vec3> x;
  std::vector<double> r;
  PourLayer(c_, z0, z1, want, SizePicker(c_.sizes), rng_, &x, &r);
  if (x.empty()) {
    std::ostringstream o;
    o << "the pour's insertion layer (z " << z0 << " to " << z1 << " m) has no room for a particle with "
      << n_ << " of " << target_ << " in: the tubes or walls block it; the count cannot be poured";
    return Status::FailedPrecondition(o.str());
  }
  const Material& mat = c_.materials.material(c_.particle_material);
  const Vec3 v0(0.0, 0.0, -c_.pour_speed);
  auto add = [&](ParticleStore& store) {
    for (size_t k = 0; k < x.size(); ++k) {
      store.Add(n_ + static_cast<int64_t>(k), x[k], r[k], mat.density, c_.particle_material);
      store.v.back() = v0;
    }
  };
  if (n_ == 0) {
    add(sim_.particles());  // not prepared yet
  } else {
    SimulationState state = sim_.SaveState(rng_.state);
    add(state.particles);
    state.x_at_build.insert(state.x_at_build.end(), x.begin(), x.end());
    sim_.particles() = state.particles;
    if (Status s = sim_.Prepare(); !s.ok()) return s;
    if (Status s = sim_.RestoreState(state); !s.ok()) return s;
  }
  n_ += static_cast<int64_t>(x.size());
  prog_.particles = n_;
  return Status::Ok();
}

Status StudyRun::Pour() {
  if (c_.fill_mode != FillMode::kPoured) return Status::Ok();
  // Batch b enters at step b x period: a checkpoint at a multiple of the
  // period is taken after that step's batch.
  while (n_ < target_) {
    const int64_t next = (sim_.step_count() / pour_period_steps_ + 1) * pour_period_steps_;
    while (sim_.step_count() < next) {
      sim_.Step(std::min<int64_t>(kCheckEvery, next - sim_.step_count()));
      if (sim_.step_count() == next) {
        if (Status s = InsertBatch(); !s.ok()) return s;
      }
      if (Status s = EndOfSettleChunk(Phase::kFilling, "filling"); !s.ok()) return s;
    }
  }
  fill_t_ = sim_.time();
  return Status::Ok();
}

void StudyRun::MaybeCheckpoint(Phase phase) {
  if (!cp_.due || !cp_.save || !cp_.due(sim_.step_count())) return;
  StudyCheckpoint s;
  s.phase = phase;
  s.sim = sim_.SaveState(rng_.state);
  s.walls = sim_.walls();
  s.settle_time = settle_t_;
  s.fill_time = fill_t_;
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
  target_ = FillCount(c_);
  SetPourPeriod();
  settle_t_ = s.settle_time;
  fill_t_ = s.fill_time;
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
    // One series per region and voidage area of this study: a checkpoint of
    // the same case from a build that made other default regions (narrow
    // beds lost MFRL/MFRR at 94b221a) would otherwise be summed into the
    // wrong areas, or past the end.
    auto fits = [](const AreaAccumulator::Sums& sums, size_t areas) {
      return sums.m.size() == areas && sums.mvx.size() == areas && sums.mvz.size() == areas &&
             sums.solid.size() == areas;
    };
    if (!fits(s.recorder.regions, c_.regions.size()) || !fits(s.recorder.voidages, c_.voidage_areas.size())) {
      return Status::InvalidArgument("the checkpoint's discharge record has " +
                                     std::to_string(s.recorder.regions.m.size()) + " regions and " +
                                     std::to_string(s.recorder.voidages.m.size()) + " voidage areas, the study " +
                                     std::to_string(c_.regions.size()) + " and " +
                                     std::to_string(c_.voidage_areas.size()));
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
      if (Status s = EndOfSettleChunk(Phase::kSettling, "settling"); !s.ok()) return s;
    }
    settle_interval_steps_ = 0;
    const double ke = sim_.KineticEnergy() / n_;
    const double vmax = sim_.MaxSpeed();
    if (ke < c_.settle_ke_per_particle && vmax < speed_limit) break;
    if (settle_t_ - fill_t_ >= c_.settle_max_time) {
      std::ostringstream o;
      o << "the bed did not come to rest within settle_max_time = " << c_.settle_max_time
        << " s" << (fill_t_ > 0 ? " after the pour" : "") << " (kinetic energy " << ke
        << " J per particle, limit " << c_.settle_ke_per_particle << "; largest speed " << vmax << " m/s, limit " << speed_limit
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
    if (Status s = EndOfChunk(Phase::kDischarging, "discharging"); !s.ok()) return s;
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
  if (from == Phase::kQueued || from == Phase::kFilling) {
    if (Status s = run.Pour(); !s.ok()) return s;
  }
  if (from != Phase::kDischarging) {
    if (Status s = run.Settle(); !s.ok()) return s;
    if (Status s = run.TagTracers(); !s.ok()) return s;
  }
  if (Status s = run.Discharge(); !s.ok()) return s;
  return run.Summarise();
}

}  // namespace hxdem
