// The discharge recorder on a hand-moved bed (no simulation): exit times
// interpolated at z = 0, and a state saved half-way and restored into a fresh
// recorder giving bitwise the results of an uninterrupted record.
#include "hxdem/discharge_recorder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hxdem {
namespace {

// A column of particles 0.1 m apart in z (ids 0..n-1 from the bottom, at
// z = 0.05, 0.15, ...), falling at `speed` m/s; the top two are tracers.
struct FallingBed {
  StudyConfig c;
  ParticleStore p;
  std::vector<int32_t> index_of;
  TracerLayer layer;
  double speed = 0.01;  // simulated [m/s]

  explicit FallingBed(int n) {
    c.width = 0.5;
    c.depth = 0.1;
    c.height = 0.8;
    c.time_scale = 10.0;
    c.sample_interval_physical = 1.0;
    c.regions = {{"all", {{0.0, 0.5, 0.0, 0.8}}}};
    c.voidage_areas = c.regions;
    for (int id = 0; id < n; ++id) {
      p.Add(id, Vec3(0.25, 0.05, 0.05 + 0.1 * id), 0.02, 1000.0, 0);
      index_of.push_back(id);
    }
    for (int id = n - 2; id < n; ++id) {
      layer.ids.push_back(id);
      layer.x0.push_back(0.25);
    }
    layer.tracked = {n - 1};
  }
  // Moves every particle to its place at simulated time t.
  void MoveTo(double t) {
    for (size_t i = 0; i < p.size(); ++i) {
      p.x[i][2] = 0.05 + 0.1 * static_cast<double>(i) - speed * t;
      p.v[i] = Vec3(0, 0, -speed);
    }
  }
};

constexpr double kTref = 100.0;  // reference discharge time [s] physical
constexpr double kDt = 0.25;     // simulated seconds between observations

TEST(DischargeRecorderTest, ExitTimeIsInterpolatedAtTheOutlet) {
  FallingBed bed(4);
  DischargeRecorder rec(bed.c, bed.layer, bed.p, bed.index_of, kTref, 1);
  for (int k = 1; k <= 200 && rec.tracers_out() < rec.tracers_total(); ++k) {
    bed.MoveTo(k * kDt);
    rec.Observe(bed.p, bed.index_of, k * kDt, 0.0);
  }
  rec.Finish(bed.p, bed.index_of);
  StudyResult r;
  rec.Summarise(&r);
  ASSERT_EQ(r.tracers_out, 2);
  // Tracer at z0 = 0.25 m falling 0.01 m/s crosses z = 0 at t = 25 s
  // simulated, 250 s physical (K = 10); linear motion interpolates exactly.
  EXPECT_NEAR(r.tracers[0].time, 250.0, 1e-9);
  EXPECT_NEAR(r.tracers[1].time, 350.0, 1e-9);
  EXPECT_NEAR(r.mean_residence_time, 300.0, 1e-9);
  EXPECT_TRUE(bed.p.tags[2] & kTagLeft);
  EXPECT_FALSE(bed.p.tags[0] & kTagLeft);  // not a tracer
  ASSERT_EQ(r.trajectories.size(), 1u);
  EXPECT_EQ(r.trajectories[0].id, 3);
  EXPECT_FALSE(r.patterns.empty());
}

TEST(DischargeRecorderTest, RestoredStateContinuesBitwise) {
  FallingBed a(6), b(6);
  DischargeRecorder whole(a.c, a.layer, a.p, a.index_of, kTref, 1);
  DischargeRecorder first(b.c, b.layer, b.p, b.index_of, kTref, 1);
  const int kSteps = 240, kHalf = 20;  // saved inside the averaging window
  for (int k = 1; k <= kHalf; ++k) {
    a.MoveTo(k * kDt);
    whole.Observe(a.p, a.index_of, k * kDt, -0.001 * k);
    b.MoveTo(k * kDt);
    first.Observe(b.p, b.index_of, k * kDt, -0.001 * k);
  }
  // Save half-way; a fresh recorder (as after a restart) takes the state.
  const DischargeRecorder::State saved = first.state();
  FallingBed c(6);
  DischargeRecorder resumed(c.c, c.layer, c.p, c.index_of, kTref, 1);
  resumed.set_state(saved);
  c.p.tags = b.p.tags;  // tags belong to the particles (saved with the bed)
  for (int k = kHalf + 1; k <= kSteps; ++k) {
    a.MoveTo(k * kDt);
    whole.Observe(a.p, a.index_of, k * kDt, -0.001 * k);
    c.MoveTo(k * kDt);
    resumed.Observe(c.p, c.index_of, k * kDt, -0.001 * k);
  }
  whole.Finish(a.p, a.index_of);
  resumed.Finish(c.p, c.index_of);
  StudyResult x, y;
  whole.Summarise(&x);
  resumed.Summarise(&y);
  ASSERT_EQ(x.tracers.size(), y.tracers.size());
  for (size_t k = 0; k < x.tracers.size(); ++k) EXPECT_EQ(x.tracers[k].time, y.tracers[k].time);
  EXPECT_EQ(x.field.vz, y.field.vz);
  EXPECT_EQ(x.field.solid_fraction, y.field.solid_fraction);
  EXPECT_GT(x.field.samples, 0);
  EXPECT_EQ(x.field.samples, y.field.samples);
  ASSERT_EQ(x.regions.size(), 1u);
  EXPECT_EQ(x.regions[0].vz, y.regions[0].vz);
  EXPECT_EQ(x.voidages[0].voidage, y.voidages[0].voidage);
  EXPECT_EQ(x.voidages[0].samples, y.voidages[0].samples);
  ASSERT_EQ(x.flux.size(), y.flux.size());
  for (size_t k = 0; k < x.flux.size(); ++k) EXPECT_EQ(x.flux[k].measured, y.flux[k].measured);
  EXPECT_GT(x.flux[0].measured, 0.0);
  ASSERT_EQ(x.patterns.size(), y.patterns.size());
  EXPECT_EQ(x.patterns.back().physical_time, y.patterns.back().physical_time);
  EXPECT_EQ(x.trajectories[0].physical_time, y.trajectories[0].physical_time);
  EXPECT_EQ(a.p.tags, c.p.tags);
}

}  // namespace
}  // namespace hxdem
