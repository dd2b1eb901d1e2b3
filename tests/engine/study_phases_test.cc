// RunStudy end to end on a reduced exchanger: fill, settle, tracer tagging,
// discharge and the on-line analyses, checked on one run shared by the suite
// (SetUpTestSuite), plus a few short runs for cancellation, errors and
// determinism.
//
// The reduced case (SI units): 0.6 m wide, 0.2 m high, 0.1 m periodic depth,
// one tube (radius 0.03 m) at x 0.3 m, z 0.1 m; 40 mm paper particles filled
// to 0.45 m (about 480 particles); tracer band z in [0.16, 0.2] m; time scale
// K = 500 (baffle 0.3 m/s simulated).
//
// Why these sizes: the gaps beside the tube are 0.27 m = 6.75 d. At 0.3 m
// width (3 d gaps) arches hold the bed over the tube and the lower bed drains
// away below it (planes' fluxes differed by a factor 4 and tracers stayed put
// for thousands of seconds); at K = 2000 the baffle (1.2 m/s simulated) runs
// away from the bed and the flux falls 30-40 % short. Neither is an engine
// fault, both are the physics of a bed that is too small or scaled too hard.
// One run takes about 4-8 s on one core.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "hxdem/analysis.h"
#include "hxdem/particles.h"
#include "hxdem/study.h"

namespace hxdem {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kBaffleSpeed = 6e-4;  // [m/s] physical, the StudyConfig default

StudyConfig TinyExchanger() {
  StudyConfig c;
  c.sizes = {SizeClass{0.04, 1.0}};
  c.width = 0.6;
  c.depth = 0.1;
  c.periodic_depth = true;
  c.height = 0.2;
  c.fill_height = 0.45;
  c.tubes = {{0.3, 0.1, 0.03}};
  c.baffle_speed = kBaffleSpeed;
  c.time_scale = 500.0;
  c.tracer_z0 = 0.16;
  c.tracer_z1 = 0.2;
  c.threads = 1;
  c.seed = 7;
  c.field_dx = 0.05;
  c.field_dz = 0.05;
  c.max_physical_time = 3000.0;
  c.regions = DefaultRegions(c, 0.08, 0.07);
  c.voidage_areas = DefaultVoidageAreas(c);
  // The constant torque (with its stick limit) settles this small bed in
  // 39,610 steps, the default cdt in 223,214 (hxdem-run on the same bed):
  // the phases are tested on the faster one; cdt's study path is covered by
  // the service and runner tests, which run the default.
  c.contact.rolling_model = RollingModel::kConstantTorque;
  return c;
}

// A progress report with the wall time it arrived at.
struct Stamped {
  Progress progress;
  Clock::time_point at;
};

struct CapturedRun {
  Result<StudyResult> result = Status::Internal("not run");
  std::vector<Stamped> progress;
  double wall_seconds = 0.0;
};

std::unique_ptr<CapturedRun> RunCaptured(const StudyConfig& c) {
  auto run = std::make_unique<CapturedRun>();
  const auto t0 = Clock::now();
  run->result = RunStudy(
      c, [&](const Progress& p) { run->progress.push_back({p, Clock::now()}); }, nullptr);
  run->wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return run;
}

int PhaseOrder(Phase p) { return static_cast<int>(p); }

class StudyPhasesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    run_ = RunCaptured(TinyExchanger()).release();
    std::printf("[ reduced study: %.2f s wall, %zu progress reports ]\n", run_->wall_seconds,
                run_->progress.size());
  }
  static void TearDownTestSuite() {
    delete run_;
    run_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(run_->result.ok()) << run_->result.status().message();
  }
  static const StudyResult& R() { return run_->result.value(); }

  static CapturedRun* run_;
};

CapturedRun* StudyPhasesTest::run_ = nullptr;

// ---------------------------------------------------------------------------
// Settling

TEST_F(StudyPhasesTest, SettlingEndedAtACheckWithinTheTimeLimit) {
  const RunStatistics& s = R().stats;
  const StudyConfig c = TinyExchanger();
  EXPECT_GT(s.particles, 400);
  EXPECT_LT(s.particles, 600);
  EXPECT_GT(s.settle_steps, 0);
  EXPECT_GT(s.settle_time, 0.0);
  EXPECT_LT(s.settle_time, c.settle_max_time);
  // Settling stops only at a rest check, every settle_check_interval.
  const int64_t check_steps = std::lround(c.settle_check_interval / s.dt);
  EXPECT_EQ(s.settle_steps % check_steps, 0) << "settle_steps " << s.settle_steps << ", check every "
                                             << check_steps;
  EXPECT_NEAR(s.settle_time, s.settle_steps * s.dt, 1e-9);
  EXPECT_EQ(s.steps, s.settle_steps + s.discharge_steps);
  EXPECT_GT(s.discharge_steps, 0);
  EXPECT_DOUBLE_EQ(s.time_scale, c.time_scale);
  EXPECT_GT(s.dt, 0.0);
  EXPECT_LE(s.dt, c.dt_fraction * s.rayleigh_time * (1.0 + 1e-12));
  EXPECT_EQ(s.engine_version, EngineVersion());

  // The first discharge report comes before any discharge step: it carries
  // the step count and time at which the bed was found at rest.
  const Progress* first_discharge = nullptr;
  for (const Stamped& st : run_->progress) {
    if (st.progress.phase == Phase::kDischarging) {
      first_discharge = &st.progress;
      break;
    }
  }
  ASSERT_NE(first_discharge, nullptr);
  EXPECT_EQ(first_discharge->step, s.settle_steps);
}

TEST_F(StudyPhasesTest, BedWasAtRestWhenDischargeBegan) {
  // The first pattern is taken after the first 10 discharge steps (0.43 ms
  // simulated). A bed at rest (largest speed below 0.5 x 0.3 m/s) moves the
  // tracers by less than 0.1 mm in that time; a bed still falling would not.
  ASSERT_FALSE(R().patterns.empty());
  const PatternSnapshot& p0 = R().patterns.front();
  EXPECT_LT(p0.physical_time, 1.0);
  ASSERT_EQ(p0.ids.size(), R().tracers.size());
  for (size_t k = 0; k < p0.ids.size(); ++k) {
    ASSERT_EQ(p0.ids[k], R().tracers[k].id);
    EXPECT_NEAR(p0.positions[k][0], R().tracers[k].x0, 1e-4) << "tracer " << p0.ids[k];
  }
}

TEST(StudySettlingTest, BedNotAtRestByTheTimeLimitFails) {
  // A kinetic-energy limit of 0 J is never met: settling must give up at
  // settle_max_time with a message that names it and the measured values.
  StudyConfig c = TinyExchanger();
  c.settle_ke_per_particle = 0.0;
  c.settle_max_time = 0.05;
  const Result<StudyResult> r = RunStudy(c, {}, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("settle_max_time"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("kinetic energy"), std::string::npos) << r.status().message();
}

// ---------------------------------------------------------------------------
// Tracers

TEST_F(StudyPhasesTest, TracersAreTheParticlesOfTheBandAndCarryTheTag) {
  const StudyResult& r = R();
  const StudyConfig c = TinyExchanger();
  ASSERT_GT(r.tracers_total, 0);
  EXPECT_EQ(r.tracers_total, static_cast<int64_t>(r.tracers.size()));
  int64_t tagged = 0, left = 0;
  std::set<int64_t> tracer_ids;
  for (const TracerResidence& t : r.tracers) tracer_ids.insert(t.id);
  EXPECT_EQ(tracer_ids.size(), r.tracers.size()) << "tracer ids are unique";
  const FinalParticles& f = r.final_state;
  ASSERT_EQ(f.tags.size(), f.id.size());
  for (size_t i = 0; i < f.id.size(); ++i) {
    const bool is_tracer = f.tags[i] & kTagTracer;
    tagged += is_tracer;
    left += (f.tags[i] & kTagLeft) != 0;
    EXPECT_EQ(is_tracer, tracer_ids.count(f.id[i]) == 1) << "particle " << f.id[i];
    if (f.tags[i] & kTagLeft) {
      EXPECT_TRUE(is_tracer) << "only tracers are marked as having left";
    }
  }
  EXPECT_EQ(tagged, r.tracers_total);
  EXPECT_EQ(left, r.tracers_out);
  // The centres were in the band at the start of discharge (first pattern,
  // 10 steps in: within 0.1 mm of where they were tagged).
  for (const Vec3& x : r.patterns.front().positions) {
    EXPECT_GE(x[2], c.tracer_z0 - 1e-4);
    EXPECT_LE(x[2], c.tracer_z1 + 1e-4);
  }
  // About as many as the band holds: 0.6 x W x D x band / V = 26 at random
  // packing; the lattice fill leaves the bed layered (28 per layer), so a
  // band one diameter thick holds between one and two layers' worth.
  const double expected = 0.6 * c.width * c.depth * (c.tracer_z1 - c.tracer_z0) / (M_PI / 6.0 * 0.064e-3);
  EXPECT_GT(r.tracers_total, 0.5 * expected);
  EXPECT_LT(r.tracers_total, 2.2 * expected);
}

TEST_F(StudyPhasesTest, EveryParticleInTheBandIsATracer) {
  // The band does not change fill or settling, so a run tagging the whole bed
  // settles to the same state; its first pattern (10 steps into discharge)
  // shows where every particle was. It stops after 1 s of physical time.
  StudyConfig all = TinyExchanger();
  all.tracer_z0 = -1.0;
  all.tracer_z1 = 10.0;
  all.max_physical_time = 1.0;
  const Result<StudyResult> everything = RunStudy(all, {}, nullptr);
  ASSERT_TRUE(everything.ok()) << everything.status().message();
  EXPECT_EQ(everything->tracers_total, everything->stats.particles);
  EXPECT_EQ(everything->tracers_out, 0) << "nothing leaves in 1 s";
  EXPECT_TRUE(std::isnan(everything->mean_residence_time));
  for (const TracerResidence& t : everything->tracers) EXPECT_TRUE(std::isnan(t.time));

  // Which particles are in [0.16, 0.2] m, clear of the edges by 0.1 mm.
  const StudyConfig c = TinyExchanger();
  std::set<int64_t> inside, outside;
  const PatternSnapshot& p0 = everything->patterns.front();
  for (size_t k = 0; k < p0.ids.size(); ++k) {
    const double z = p0.positions[k][2];
    if (z > c.tracer_z0 + 1e-4 && z < c.tracer_z1 - 1e-4) inside.insert(p0.ids[k]);
    if (z < c.tracer_z0 - 1e-4 || z > c.tracer_z1 + 1e-4) outside.insert(p0.ids[k]);
  }
  // Compare with the suite's run, which settled identically.
  std::set<int64_t> tagged;
  for (const TracerResidence& t : R().tracers) tagged.insert(t.id);
  for (int64_t id : inside) EXPECT_EQ(tagged.count(id), 1u) << "particle " << id << " is in the band";
  for (int64_t id : outside) EXPECT_EQ(tagged.count(id), 0u) << "particle " << id << " is outside";
  EXPECT_GT(inside.size(), 0u);
}

// With an absolute settle speed limit two runs at different K settle to the
// same bed: the settle phase does not see K (the baffle is still), so the
// step at which the test passes and the tracer layer are identical.
TEST_F(StudyPhasesTest, AbsoluteSettleLimitGivesOneBedForEveryK) {
  auto run = [](double k) {
    StudyConfig c = TinyExchanger();
    c.time_scale = k;
    c.settle_max_speed = 0.15;
    c.max_physical_time = 1.0;
    return RunStudy(c, {}, nullptr);
  };
  const Result<StudyResult> a = run(500.0), b = run(2000.0);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(a->stats.settle_steps, b->stats.settle_steps);
  ASSERT_EQ(a->tracers.size(), b->tracers.size());
  for (size_t k = 0; k < a->tracers.size(); ++k) {
    EXPECT_EQ(a->tracers[k].id, b->tracers[k].id);
    EXPECT_EQ(a->tracers[k].x0, b->tracers[k].x0);
  }
}

// A run stopped while tracers are still inside (at 300 s physical, about the
// plug-flow time of the band) does not drop them: the bins count them, and
// each bin's mean with them counted at the stop time is the weighted mean of
// the tracers that left and the stop RT, a lower bound above the plain mean.
TEST_F(StudyPhasesTest, TracersInsideAtTheStopAreCountedPerBin) {
  StudyConfig c = TinyExchanger();
  c.max_physical_time = 300.0;
  const Result<StudyResult> r = RunStudy(c, {}, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_GT(r->tracers_out, 0);
  ASSERT_LT(r->tracers_out, r->tracers_total) << "the stop should catch some tracers inside";
  const double stop_rt = r->stats.discharge_physical_time / r->mean_residence_time;
  int64_t censored = 0, checked = 0;
  for (const RtBin& b : r->rt_profile) {
    censored += b.censored;
    if (b.censored == 0 || b.count == 0) continue;
    ++checked;
    EXPECT_NEAR(b.mean_censored_at_stop, (b.mean * b.count + stop_rt * b.censored) / (b.count + b.censored),
                1e-12)
        << b.label;
    EXPECT_GE(b.mean_censored_at_stop, b.mean) << b.label;
  }
  EXPECT_EQ(censored, r->tracers_total - r->tracers_out);
  EXPECT_GT(checked, 0) << "no bin with tracers both out and in";
}

TEST_F(StudyPhasesTest, EveryTracerLeavesWithAFinitePositiveTime) {
  const StudyResult& r = R();
  EXPECT_EQ(r.tracers_out, r.tracers_total);
  double latest = 0.0;
  for (const TracerResidence& t : r.tracers) {
    EXPECT_TRUE(std::isfinite(t.time)) << "tracer " << t.id;
    EXPECT_GT(t.time, 0.0) << "tracer " << t.id;
    latest = std::max(latest, t.time);
  }
  EXPECT_LE(latest, r.stats.discharge_physical_time);
  EXPECT_LT(r.stats.discharge_physical_time, TinyExchanger().max_physical_time);
}

TEST_F(StudyPhasesTest, MeanRtIsOneAndMeanTimeNearPlugFlow) {
  const StudyResult& r = R();
  double rt = 0.0, t = 0.0;
  for (const TracerResidence& tr : r.tracers) {
    rt += tr.rt;
    t += tr.time;
  }
  EXPECT_NEAR(rt / r.tracers.size(), 1.0, 1e-12);
  EXPECT_NEAR(t / r.tracers.size(), r.mean_residence_time, 1e-9 * r.mean_residence_time);
  // Plug flow at the baffle speed takes (band centre) / v_b = 0.18 / 6e-4 =
  // 300 s; the bed around the tube is slower, the major flow a little faster.
  // Reported times are simulated x K: a missing K would be off by 500 x.
  EXPECT_GT(r.mean_residence_time, 0.75 * 300.0);
  EXPECT_LT(r.mean_residence_time, 1.5 * 300.0);
}

TEST_F(StudyPhasesTest, TrajectoriesAndPatterns) {
  const StudyResult& r = R();
  ASSERT_EQ(r.trajectories.size(), size_t(TinyExchanger().tracked_particles));
  for (const Trajectory& tr : r.trajectories) {
    ASSERT_FALSE(tr.physical_time.empty());
    EXPECT_EQ(tr.physical_time.size(), tr.positions.size());
    for (size_t k = 1; k < tr.physical_time.size(); ++k) EXPECT_GT(tr.physical_time[k], tr.physical_time[k - 1]);
  }
  // Default patterns at 0, 1/4, ..., 1 of H / v_b plus the end of discharge.
  ASSERT_GE(r.patterns.size(), 5u);
  for (size_t k = 1; k < r.patterns.size(); ++k) {
    EXPECT_GT(r.patterns[k].physical_time, r.patterns[k - 1].physical_time);
  }
  for (const Vec3& x : r.patterns.back().positions) EXPECT_LT(x[2], 0.0) << "all tracers are out at the end";
}

// ---------------------------------------------------------------------------
// Analyses

TEST_F(StudyPhasesTest, MassBalanceThroughEveryPlane) {
  // Tolerances: the planes must agree with each other within 15 % (mass
  // conservation: the hold-up between planes changes little in the steady
  // part) and with the baffle flux within 25 %. The bed is 15 x 2.5 particles
  // in cross-section; the expected flux uses the solid fraction of the solids
  // discharged during the window, on a baffle retreating at 0.3 m/s
  // simulated. Sign or factor-K errors would be far outside.
  const std::vector<FluxCheck>& flux = R().flux;
  ASSERT_EQ(flux.size(), 4u) << "automatic planes at 0, H/4, H/2, 3H/4";
  double lo = 1e300, hi = 0.0;
  for (const FluxCheck& f : flux) {
    SCOPED_TRACE("plane z = " + std::to_string(f.z) + " m");
    EXPECT_GT(f.measured, 0.0) << "solids move down";
    EXPECT_GT(f.expected, 0.0);
    EXPECT_NEAR(f.relative_error, f.measured / f.expected - 1.0, 1e-12);
    EXPECT_LT(std::abs(f.relative_error), 0.25) << "measured " << f.measured << " m^3/s, expected "
                                                << f.expected;
    lo = std::min(lo, f.measured);
    hi = std::max(hi, f.measured);
  }
  EXPECT_LT(hi / lo, 1.15) << "planes disagree";
}

// The flux over time: one value per sample window and plane. Its median over
// the windows must agree with the baffle flux of the same windows within the
// 25 % of MassBalanceThroughEveryPlane (a missing K or a window length off by
// a factor would be far outside).
TEST_F(StudyPhasesTest, FluxSeriesPerSampleWindow) {
  const StudyResult& r = R();
  const FluxSeries& fs = r.flux_series;
  ASSERT_GE(fs.time.size(), 10u);
  ASSERT_EQ(fs.measured.size(), fs.time.size() * r.flux.size());
  ASSERT_EQ(fs.expected.size(), fs.time.size());
  for (size_t w = 1; w < fs.time.size(); ++w) EXPECT_GT(fs.time[w], fs.time[w - 1]);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  // The middle half of the discharge: the bed is above every plane.
  const size_t w0 = fs.time.size() / 4, w1 = 3 * fs.time.size() / 4;
  const double expected = median(std::vector<double>(fs.expected.begin() + w0, fs.expected.begin() + w1));
  EXPECT_GT(expected, 0.0);
  for (size_t k = 0; k < r.flux.size(); ++k) {
    std::vector<double> plane;
    for (size_t w = w0; w < w1; ++w) plane.push_back(fs.measured[w * r.flux.size() + k]);
    EXPECT_NEAR(median(plane) / expected, 1.0, 0.25) << "plane z = " << r.flux[k].z << " m";
  }
}

// Every particle is in each snapshot, and the tracers sit where the tracer
// list says they are.
TEST_F(StudyPhasesTest, PatternsHoldTheWholeBed) {
  const StudyResult& r = R();
  for (const PatternSnapshot& s : r.patterns) {
    ASSERT_EQ(s.bed_positions.size(), static_cast<size_t>(r.stats.particles));
    ASSERT_EQ(s.bed_velocities.size(), static_cast<size_t>(r.stats.particles));
    for (size_t k = 0; k < s.ids.size(); ++k) {
      EXPECT_EQ(s.bed_positions[static_cast<size_t>(s.ids[k])], s.positions[k]) << "tracer " << s.ids[k];
    }
  }
}

TEST_F(StudyPhasesTest, RtProfileCountsEveryTracerThatLeft) {
  const StudyResult& r = R();
  // Automatic bins: floor(0.6 m / 2 d) = 7 across the width.
  ASSERT_EQ(r.rt_profile.size(), 7u);
  EXPECT_DOUBLE_EQ(r.rt_profile.front().x0, 0.0);
  EXPECT_NEAR(r.rt_profile.back().x1, TinyExchanger().width, 1e-12);
  int64_t count = 0;
  for (const RtBin& b : r.rt_profile) {
    count += b.count;
    if (b.count > 0) {
      EXPECT_LE(b.min, b.mean);
      EXPECT_LE(b.mean, b.max);
    }
  }
  EXPECT_EQ(count, r.tracers_out);
}

TEST_F(StudyPhasesTest, FieldGridMatchesConfiguration) {
  const FieldGrid& g = R().field;
  const StudyConfig c = TinyExchanger();
  EXPECT_EQ(g.nx, 12);  // 0.6 / 0.05
  EXPECT_EQ(g.nz, 4);   // 0.2 / 0.05
  EXPECT_NEAR(g.nx * g.dx, c.width, 1e-12);
  EXPECT_NEAR(g.nz * g.dz, c.height, 1e-12);
  EXPECT_DOUBLE_EQ(g.x0, 0.0);
  EXPECT_DOUBLE_EQ(g.z0, 0.0);
  const size_t cells = size_t(g.nx) * g.nz;
  EXPECT_EQ(g.vx.size(), cells);
  EXPECT_EQ(g.vz.size(), cells);
  EXPECT_EQ(g.solid_fraction.size(), cells);
  EXPECT_EQ(g.slow_cell.size(), cells);
  // Samples every 2 s over the steady part [0.1, 0.9] x 333 s: about 133.
  EXPECT_GT(g.samples, 120);
  EXPECT_LT(g.samples, 140);
  double m = 0.0, mvz = 0.0;
  for (size_t k = 0; k < cells; ++k) {
    EXPECT_GE(g.solid_fraction[k], 0.0);
    EXPECT_LT(g.solid_fraction[k], 0.75) << "cell " << k << " denser than any sphere packing";
    m += g.solid_fraction[k];
    mvz += g.solid_fraction[k] * g.vz[k];
  }
  // The bed moves down at about the baffle speed (physical units).
  EXPECT_LT(mvz / m, -0.5 * kBaffleSpeed);
  EXPECT_GT(mvz / m, -1.5 * kBaffleSpeed);
}

TEST_F(StudyPhasesTest, RegionsAndVoidages) {
  const StudyResult& r = R();
  const StudyConfig c = TinyExchanger();
  ASSERT_EQ(r.regions.size(), c.regions.size());
  for (size_t k = 0; k < r.regions.size(); ++k) {
    const RegionVelocity& v = r.regions[k];
    SCOPED_TRACE(v.name);
    EXPECT_EQ(v.name, c.regions[k].name);
    // The part that can hold solids: the rectangles less the tubes' parts
    // inside (the FAR holds the tube).
    double area = 0.0;
    for (const Rect& rc : c.regions[k].rects) {
      area += (rc.x1 - rc.x0) * (rc.z1 - rc.z0);
      for (const TubeSpec& t : c.tubes) area -= DiscRectArea(t.x, t.z, t.radius, rc);
    }
    EXPECT_NEAR(v.area, area, 1e-12);
    EXPECT_LT(v.vz, 0.0);
    EXPECT_GT(v.vz, -2.0 * kBaffleSpeed);
    EXPECT_GT(v.solid_fraction, 0.2);
    EXPECT_LT(v.solid_fraction, 0.7);
  }
  ASSERT_EQ(r.voidages.size(), c.voidage_areas.size());
  double below = 0.0, major = 0.0;
  for (const VoidageResult& v : r.voidages) {
    SCOPED_TRACE(v.name);
    EXPECT_EQ(v.samples, r.field.samples);
    EXPECT_GT(v.voidage, 0.3);
    EXPECT_LT(v.voidage, 1.0);
    EXPECT_GE(v.std_error, 0.0);
    EXPECT_LT(v.std_error, 0.1);
    if (v.name == "below lower tubes") below = v.voidage;
    if (v.name == "major flow regions") major = v.voidage;
  }
  // The paper's finding: the bed is looser below the tubes than in the major flow.
  EXPECT_GT(below, major);
}

// ---------------------------------------------------------------------------
// Progress

TEST_F(StudyPhasesTest, ProgressPhasesInOrderAndFractionNonDecreasing) {
  const std::vector<Stamped>& p = run_->progress;
  ASSERT_GE(p.size(), 4u);
  EXPECT_EQ(p.front().progress.phase, Phase::kFilling);
  EXPECT_EQ(p.back().progress.phase, Phase::kAnalysing);
  EXPECT_DOUBLE_EQ(p.back().progress.fraction, 1.0);
  std::set<Phase> seen;
  for (size_t k = 0; k < p.size(); ++k) {
    seen.insert(p[k].progress.phase);
    EXPECT_GE(p[k].progress.fraction, 0.0);
    EXPECT_LE(p[k].progress.fraction, 1.0);
    if (k == 0) continue;
    const Progress& a = p[k - 1].progress;
    const Progress& b = p[k].progress;
    EXPECT_GE(PhaseOrder(b.phase), PhaseOrder(a.phase)) << "report " << k;
    EXPECT_GE(b.fraction, a.fraction) << "report " << k << " (" << "phase " << static_cast<int>(b.phase) << ")";
    EXPECT_GE(b.step, a.step);
    EXPECT_GE(b.tracers_out, a.tracers_out);
  }
  for (Phase ph : {Phase::kFilling, Phase::kSettling, Phase::kDischarging, Phase::kAnalysing}) {
    EXPECT_EQ(seen.count(ph), 1u) << "phase " << static_cast<int>(ph);
  }
  for (const Stamped& s : p) {
    if (s.progress.phase == Phase::kDischarging) {
      EXPECT_EQ(s.progress.tracers_total, R().tracers_total);
      EXPECT_EQ(s.progress.particles, R().stats.particles);
    }
  }
}

TEST_F(StudyPhasesTest, ObserverCalledAtMostFiveTimesPerSecond) {
  // Within a phase, reports are at least 0.2 s apart (the first report of a
  // phase and the final one are forced). 10 ms slack for the clock reads
  // around the observer call.
  const std::vector<Stamped>& p = run_->progress;
  int forced = 0;
  for (size_t k = 1; k < p.size(); ++k) {
    const bool new_phase = p[k].progress.phase != p[k - 1].progress.phase;
    const bool final = k + 1 == p.size();
    if (new_phase || final) {
      ++forced;
      continue;
    }
    const double gap = std::chrono::duration<double>(p[k].at - p[k - 1].at).count();
    EXPECT_GE(gap, 0.19) << "reports " << k - 1 << " and " << k << " (" << "phase " << static_cast<int>(p[k].progress.phase) << ")";
  }
  EXPECT_LE(static_cast<double>(p.size()), 5.0 * run_->wall_seconds + forced + 2);
}

// ---------------------------------------------------------------------------
// Cancellation

// Runs the tiny study with an observer that sets the stop flag on the first
// report of `phase`; returns the result and the seconds from stop to return.
std::pair<Result<StudyResult>, double> CancelIn(Phase phase) {
  std::atomic<bool> stop{false};
  Clock::time_point stopped_at;
  Result<StudyResult> r = RunStudy(
      TinyExchanger(),
      [&](const Progress& p) {
        if (p.phase == phase && !stop.load()) {
          stopped_at = Clock::now();
          stop.store(true);
        }
      },
      &stop);
  const double latency = stop.load() ? std::chrono::duration<double>(Clock::now() - stopped_at).count() : -1.0;
  return {std::move(r), latency};
}

TEST(StudyCancelTest, StopDuringDischargeReturnsCancelledQuickly) {
  auto [r, latency] = CancelIn(Phase::kDischarging);
  ASSERT_FALSE(r.ok()) << "the study ran to the end";
  EXPECT_EQ(r.status().code(), Status::Code::kCancelled) << r.status().message();
  EXPECT_NE(r.status().message().find("discharging"), std::string::npos) << r.status().message();
  EXPECT_GE(latency, 0.0);
  EXPECT_LT(latency, 0.5) << "the stop flag is polled at least every ~0.2 s";
}

TEST(StudyCancelTest, StopDuringSettlingReturnsCancelled) {
  auto [r, latency] = CancelIn(Phase::kSettling);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kCancelled) << r.status().message();
  EXPECT_NE(r.status().message().find("settling"), std::string::npos) << r.status().message();
  EXPECT_LT(latency, 0.5);
}

// ---------------------------------------------------------------------------
// Configuration errors (returned before any simulation)

TEST(StudyErrorsTest, TooManyParticlesIsInvalidArgument) {
  StudyConfig c = TinyExchanger();
  c.max_particles = 100;
  const Result<StudyResult> r = RunStudy(c, {}, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  const std::string& m = r.status().message();
  EXPECT_NE(m.find("particles"), std::string::npos) << m;
  EXPECT_NE(m.find("limit (max_particles) is 100"), std::string::npos) << m;
  EXPECT_NE(m.find("reduce"), std::string::npos) << "the message says how to fix it: " << m;
}

TEST(StudyErrorsTest, BedTooSmallForOneParticleIsInvalidArgument) {
  // 41 mm passes the width > diameter check but leaves no room for the fill
  // lattice (spacing 1.05 d = 42 mm).
  StudyConfig c = TinyExchanger();
  c.tubes.clear();
  c.regions.clear();
  c.voidage_areas.clear();
  c.width = 0.041;
  const Result<StudyResult> r = RunStudy(c, {}, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(r.status().message().find("too small"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("width"), std::string::npos) << r.status().message();
}

// RunStudy's guard (CheckStudyConfig) refuses what it cannot run, listing
// every broken precondition, before any work; the user's rules (K >= 1,
// tubes apart) are the case library's.
TEST(StudyErrorsTest, BrokenPreconditionsAreListedBeforeAnyWork) {
  StudyConfig c = TinyExchanger();
  c.time_scale = 0.0;
  c.tubes.push_back({0.31, 0.12, 0.0});  // no radius
  const Result<StudyResult> r = RunStudy(c, {}, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(r.status().message().find("time_scale"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find(".radius must be > 0"), std::string::npos) << r.status().message();
}

// ---------------------------------------------------------------------------
// Determinism

TEST_F(StudyPhasesTest, TwoThreadsGiveBitwiseIdenticalTracerTimes) {
  // Note: with about 480 particles the Simulation itself steps on one thread
  // (SimulationOptions::min_particles_per_thread = 1000, not settable from a
  // StudyConfig); the analyses' OpenMP loops do run in parallel.
  // engine/determinism_test covers multi-threaded stepping.
  StudyConfig c = TinyExchanger();
  c.threads = 2;
  const Result<StudyResult> two = RunStudy(c, {}, nullptr);
  ASSERT_TRUE(two.ok()) << two.status().message();
  const StudyResult& a = R();
  const StudyResult& b = two.value();
  ASSERT_EQ(a.tracers.size(), b.tracers.size());
  for (size_t k = 0; k < a.tracers.size(); ++k) {
    EXPECT_EQ(a.tracers[k].id, b.tracers[k].id);
    EXPECT_EQ(0, std::memcmp(&a.tracers[k].time, &b.tracers[k].time, sizeof(double)))
        << "tracer " << a.tracers[k].id << ": " << a.tracers[k].time << " vs " << b.tracers[k].time;
  }
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  ASSERT_EQ(a.final_state.position.size(), b.final_state.position.size());
  EXPECT_EQ(0, std::memcmp(a.final_state.position.data(), b.final_state.position.data(),
                           a.final_state.position.size() * sizeof(Vec3)))
      << "final positions differ";
  ASSERT_EQ(a.field.solid_fraction.size(), b.field.solid_fraction.size());
  EXPECT_EQ(0, std::memcmp(a.field.solid_fraction.data(), b.field.solid_fraction.data(),
                           a.field.solid_fraction.size() * sizeof(double)))
      << "fields differ";
  for (size_t k = 0; k < a.flux.size() && k < b.flux.size(); ++k) {
    EXPECT_EQ(0, std::memcmp(&a.flux[k].measured, &b.flux[k].measured, sizeof(double)));
  }
}

}  // namespace
}  // namespace hxdem
