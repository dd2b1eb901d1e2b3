// The discharge recorder on a hand-moved bed (no simulation): exit times
// interpolated at z = 0; the averaging window cut when the bed surface falls
// below the inlet + margin (and not cut while it stays above); a state saved
// half-way and restored into a fresh recorder giving bitwise the results of
// an uninterrupted record.
#include "hxdem/discharge_recorder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace hxdem {
namespace {

// A column of particles 0.1 m apart in z (ids 0..n-1 from the bottom, at
// z = 0.05, 0.15, ..., x = 0.25), falling at `speed` m/s; the top two are
// tracers. Five more columns of the same heights (ids n.., not tracers) fill
// the rest of the 0.5 m width, so that the bed surface (BedSurfaceHeight:
// six columns of 1/12 m, two diameters or more) is the top of the stack,
// 0.05 + 0.1 (n - 1) + 0.02 - speed t, in every column.
struct FallingBed {
  StudyConfig c;
  ParticleStore p;
  std::vector<int32_t> index_of;
  TracerLayer layer;
  double speed = 0.01;  // simulated [m/s]
  std::vector<double> z0;  // by index

  explicit FallingBed(int n) {
    c.width = 0.5;
    c.depth = 0.1;
    c.height = 0.8;
    c.time_scale = 10.0;
    c.sample_interval_physical = 1.0;
    c.regions = {{"all", {{0.0, 0.5, 0.0, 0.8}}}};
    c.voidage_areas = c.regions;
    const double other_x[] = {0.5 / 12, 0.5 * 3 / 12, 0.5 * 5 / 12, 0.5 * 9 / 12, 0.5 * 11 / 12};
    for (int col = -1; col < 5; ++col) {
      for (int row = 0; row < n; ++row) {
        const int id = static_cast<int>(p.size());
        p.Add(id, Vec3(col < 0 ? 0.25 : other_x[col], 0.05, 0.05 + 0.1 * row), 0.02, 1000.0, 0);
        index_of.push_back(id);
        z0.push_back(0.05 + 0.1 * row);
      }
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
      p.x[i][2] = z0[i] - speed * t;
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

// Observes `bed` every kDt simulated seconds up to `t_end` and summarises.
StudyResult Record(FallingBed& bed, double t_ref, double t_end) {
  DischargeRecorder rec(bed.c, bed.layer, bed.p, bed.index_of, t_ref, 1);
  for (int k = 1; k * kDt <= t_end + 1e-12; ++k) {
    bed.MoveTo(k * kDt);
    rec.Observe(bed.p, bed.index_of, k * kDt, 0.0);
  }
  rec.Finish(bed.p, bed.index_of);
  StudyResult r;
  rec.Summarise(&r);
  return r;
}

TEST(DischargeRecorderTest, WindowEndsWhenTheSurfaceFallsBelowInletPlusMargin) {
  // 12 rows: surface 1.17 - 0.01 t [m] (t simulated). Inlet 0.8 m + margin
  // 0.101 m = 0.901 m, reached at t = 26.9 s; observations (and samples: the
  // 1 s physical interval is 0.1 s simulated, shorter than kDt) every
  // 0.25 s, so the first sample below is at t = 27.0 s, 270 s physical
  // (K = 10). Requested window: [0.1, 0.9] x 1000 s = [100, 900] s physical.
  FallingBed bed(12);
  bed.c.surface_margin = 0.101;
  const StudyResult r = Record(bed, 1000.0, 40.0);
  const AveragingWindow& w = r.window;
  EXPECT_DOUBLE_EQ(w.requested_start, 100.0);
  EXPECT_DOUBLE_EQ(w.requested_end, 900.0);
  EXPECT_TRUE(w.shortened);
  EXPECT_NEAR(w.surface_below_at, 270.0, 1e-9);
  EXPECT_NEAR(w.end, 270.0, 1e-9);
  EXPECT_DOUBLE_EQ(w.start, 100.0);
  EXPECT_NEAR(w.surface_at_end, 1.17 - 0.27, 1e-12);
  EXPECT_DOUBLE_EQ(w.inlet_z, 0.8);
  EXPECT_DOUBLE_EQ(w.margin, 0.101);
  // Samples at t = 10.0, 10.25, ..., 26.75 s: 68; the field, regions and
  // voidages use exactly those.
  EXPECT_EQ(w.samples, 68);
  EXPECT_EQ(r.field.samples, 68);
  EXPECT_EQ(r.voidages[0].samples, 68);
  // Errors: the used 170 s hold 2 batches of d / v_b = 0.04 / 6e-4 s.
  EXPECT_NEAR(w.correlation_time, 0.04 / 6e-4, 1e-9);
  EXPECT_EQ(w.error_batches, 2);
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].samples, 68);
  EXPECT_NEAR(r.regions[0].vz_std_error, 0.0, 1e-15) << "every particle at the same speed";
  // A stack 0.1 m apart sliding through [0, 0.8] m with its top above:
  // the solid volume inside is the same at every sample.
  EXPECT_NEAR(r.regions[0].solid_fraction_std_error, 0.0, 1e-12);
  EXPECT_EQ(r.regions[0].solid_fraction_std_error, r.voidages[0].std_error);
  // The surface series covers every sample of the discharge (160).
  ASSERT_EQ(w.surface_time.size(), 160u);
  EXPECT_NEAR(w.surface_z[0], 1.17 - 0.01 * kDt, 1e-12);
  EXPECT_NE(w.note.find("averaging window shortened to [100.0, 270.0] s: the bed surface fell below inlet + "
                        "margin (0.901 m) at 270.0 s"),
            std::string::npos)
      << w.note;
}

TEST(DischargeRecorderTest, WindowIsKeptWhileTheSurfaceStaysAbove) {
  // The same bed, margin 0.1 m: below 0.9 m only after t = 27 s simulated,
  // 270 s physical; the requested window [25, 225] s ends before.
  FallingBed bed(12);
  bed.c.surface_margin = 0.1;
  const StudyResult r = Record(bed, 250.0, 26.0);
  const AveragingWindow& w = r.window;
  EXPECT_FALSE(w.shortened);
  EXPECT_DOUBLE_EQ(w.start, 25.0);
  EXPECT_DOUBLE_EQ(w.end, 225.0);
  EXPECT_TRUE(std::isnan(w.surface_below_at)) << "still above when the discharge stopped at 260 s";
  EXPECT_TRUE(std::isnan(w.surface_at_end));
  // Samples at t = 2.5, 2.75, ..., 22.5 s: 81.
  EXPECT_EQ(w.samples, 81);
  EXPECT_EQ(r.voidages[0].samples, 81);
  EXPECT_NE(w.note.find("as requested"), std::string::npos) << w.note;
}

TEST(DischargeRecorderTest, WindowIsEmptyWhenTheSurfaceStartsBelow) {
  // Surface 1.17 m at most, inlet + margin 1.3 m: no sample is averaged.
  FallingBed bed(12);
  bed.c.surface_margin = 0.5;
  const StudyResult r = Record(bed, 1000.0, 20.0);
  const AveragingWindow& w = r.window;
  EXPECT_TRUE(w.shortened);
  EXPECT_EQ(w.samples, 0);
  EXPECT_EQ(r.field.samples, 0);
  EXPECT_NEAR(w.surface_below_at, kDt * 10.0, 1e-12) << "the first sample";
  EXPECT_EQ(w.start, w.end);
  EXPECT_NE(w.note.find("averaging window empty"), std::string::npos) << w.note;
}

TEST(DischargeRecorderTest, WindowEndsWithTheDischarge) {
  // The run stops at 150 s physical, inside the requested [100, 900] s.
  FallingBed bed(12);
  bed.c.surface_margin = 0.1;
  const StudyResult r = Record(bed, 1000.0, 15.0);
  EXPECT_TRUE(r.window.shortened);
  EXPECT_DOUBLE_EQ(r.window.end, 150.0);
  EXPECT_NE(r.window.note.find("the discharge ended at 150.0 s"), std::string::npos) << r.window.note;
}

// A region holding a tube measures its solid fraction over the part that
// can hold solids, as a voidage area does: the bed of 12 rows (top above
// z = 0.8 m throughout) keeps 8 sphere volumes per column inside
// z in [0, 0.8] m at every sample, so "around the tube" (x 0.25-0.375 m:
// the columns at x = 0.25 and 0.375 m, each half inside) holds one column's
// 8 spheres, over (0.125 x 0.8 m - pi (0.03 m)^2) x depth. The tube at
// x = 0.3125 m, z = 0.4 m lies in the gap between the two columns (their
// spheres reach 0.27 and from 0.355 m), so it moves no sphere. A region
// with no tube inside is bitwise the same with the tube as without, and no
// region's velocity depends on it.
TEST(DischargeRecorderTest, ARegionHoldingATubeMeasuresOnlyWhereSolidsCanBe) {
  constexpr double kTubeR = 0.03;
  FallingBed with(12), without(12);
  for (FallingBed* b : {&with, &without}) {
    b->c.surface_margin = 0.1;
    b->c.regions = {{"around the tube", {{0.25, 0.375, 0.0, 0.8}}}, {"left", {{0.0, 0.2, 0.0, 0.8}}}};
  }
  with.c.tubes = {{0.3125, 0.4, kTubeR}};
  const StudyResult r = Record(with, 1000.0, 15.0), o = Record(without, 1000.0, 15.0);
  ASSERT_EQ(r.regions.size(), 2u);
  ASSERT_EQ(o.regions.size(), 2u);
  const double sphere = 4.0 / 3.0 * M_PI * 0.02 * 0.02 * 0.02;
  const double rect = 0.125 * 0.8, tube = M_PI * kTubeR * kTubeR;
  EXPECT_NEAR(r.regions[0].area, rect - tube, 1e-15);
  EXPECT_NEAR(o.regions[0].area, rect, 1e-15);
  // SphereRectVolume's contract: 1e-6 of a cut sphere (here 16 halves and
  // the slivers at z = 0 and 0.8 m).
  const double tol = 20 * 1e-6 * sphere / (0.1 * (rect - tube));
  EXPECT_NEAR(r.regions[0].solid_fraction, 8 * sphere / (0.1 * (rect - tube)), tol);
  EXPECT_NEAR(o.regions[0].solid_fraction, 8 * sphere / (0.1 * rect), tol);
  // Only the divisor moves: the ratio of the two is the areas', to rounding.
  EXPECT_NEAR(r.regions[0].solid_fraction / o.regions[0].solid_fraction, rect / (rect - tube), 1e-14);
  // The same bits (the errors are NaN here: the window's 50 s physical
  // hold fewer than 2 batches of d / v_b = 0.04 / 6e-4 s = 66.7 s).
  auto bits = [](double v) {
    uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  EXPECT_EQ(bits(r.regions[0].vz), bits(o.regions[0].vz));
  EXPECT_EQ(bits(r.regions[0].vx), bits(o.regions[0].vx));
  EXPECT_EQ(bits(r.regions[0].vz_std_error), bits(o.regions[0].vz_std_error));
  // No tube in "left": every number the same bits.
  EXPECT_EQ(bits(r.regions[1].area), bits(o.regions[1].area));
  EXPECT_EQ(bits(r.regions[1].solid_fraction), bits(o.regions[1].solid_fraction));
  EXPECT_EQ(bits(r.regions[1].solid_fraction_std_error), bits(o.regions[1].solid_fraction_std_error));
  EXPECT_EQ(bits(r.regions[1].vz), bits(o.regions[1].vz));
  EXPECT_EQ(bits(r.regions[1].vx), bits(o.regions[1].vx));
}

// Runs a whole record and one saved after `save_at` observations and
// resumed in a fresh recorder (as after a restart): the results must be the
// same bits. Inlet 0.3 m, margin 0.081 m: the surface 0.57 - 0.01 t falls
// below 0.381 m at t = 18.9 s simulated, first seen at t = 19 s, inside the
// window [100, 900] s physical (t in [10, 90] s).
void ExpectResumedBitwise(int save_at) {
  SCOPED_TRACE("saved after observation " + std::to_string(save_at));
  constexpr double kRef = 1000.0;
  FallingBed a(6), b(6);
  a.c.height = b.c.height = 0.3;
  a.c.surface_margin = b.c.surface_margin = 0.081;
  DischargeRecorder whole(a.c, a.layer, a.p, a.index_of, kRef, 1);
  DischargeRecorder first(b.c, b.layer, b.p, b.index_of, kRef, 1);
  const int kSteps = 240;
  for (int k = 1; k <= save_at; ++k) {
    a.MoveTo(k * kDt);
    whole.Observe(a.p, a.index_of, k * kDt, -0.001 * k);
    b.MoveTo(k * kDt);
    first.Observe(b.p, b.index_of, k * kDt, -0.001 * k);
  }
  // Save; a fresh recorder (as after a restart) takes the state.
  const DischargeRecorder::State saved = first.state();
  FallingBed c(6);
  c.c.height = 0.3;
  c.c.surface_margin = 0.081;
  DischargeRecorder resumed(c.c, c.layer, c.p, c.index_of, kRef, 1);
  resumed.set_state(saved);
  c.p.tags = b.p.tags;  // tags belong to the particles (saved with the bed)
  for (int k = save_at + 1; k <= kSteps; ++k) {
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
  EXPECT_TRUE(x.window.shortened);
  EXPECT_NEAR(x.window.end, 190.0, 1e-9) << "the surface falls below at t = 19 s simulated";
  EXPECT_EQ(x.window.end, y.window.end);
  EXPECT_EQ(x.window.samples, y.window.samples);
  EXPECT_EQ(x.window.surface_z, y.window.surface_z);
  EXPECT_EQ(x.window.note, y.window.note);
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
  for (size_t k = 0; k < x.flux.size(); ++k) EXPECT_EQ(x.flux[k].expected, y.flux[k].expected);
  EXPECT_GT(x.flux[0].measured, 0.0);
  EXPECT_GT(x.flux[0].expected, 0.0);
  EXPECT_EQ(x.flux_series.expected, y.flux_series.expected);
  ASSERT_EQ(x.patterns.size(), y.patterns.size());
  EXPECT_EQ(x.patterns.back().physical_time, y.patterns.back().physical_time);
  EXPECT_EQ(x.trajectories[0].physical_time, y.trajectories[0].physical_time);
  EXPECT_EQ(a.p.tags, c.p.tags);
}

// A plug-flow bed whose flux is known exactly: six columns of spheres
// (r = 0.02 m) 0.1 m apart in z fall at 2v inside the exchanger; each sphere
// that crosses the outlet z = 0 rides on the baffle at v below it, so there
// the columns are 0.05 m apart (twice as dense: the flux is the same). The
// baffle flux is v_b W D phi with v_b = v / K and phi = 6 V / (W D 0.05),
// the solid fraction of the bed on the baffle; every plane (z = 0, 0.2, 0.4,
// 0.6 m) sees 16 crossings per column in the counted 802.5 s.
// A layer at a fixed height above the baffle (2-6 d) would at first lie in
// the looser bed above the outlet, then hold the first solids out for good:
// the expected flux is that of the solids that crossed during the window.
TEST(DischargeRecorderTest, MassBalanceOfAPlugIsExact) {
  constexpr double v = 0.01, r = 0.02, kK = 10.0;
  constexpr int kRows = 27;  // z0 = 0.05 ... 2.65 m: the surface stays above inlet + margin
  FallingBed bed(kRows);
  bed.c.surface_margin = 0.05;
  bed.c.baffle_speed = v / kK;  // physical
  auto z_at = [&](double z0, double t) { return z0 - 2 * v * t > 0 ? z0 - 2 * v * t : 0.5 * z0 - v * t; };
  DischargeRecorder rec(bed.c, bed.layer, bed.p, bed.index_of, 1000.0, 1);
  for (int k = 1; k * kDt <= 100.0 + 1e-12; ++k) {
    const double t = k * kDt;
    for (size_t i = 0; i < bed.p.size(); ++i) {
      bed.p.x[i][2] = z_at(bed.z0[i], t);
      bed.p.v[i] = Vec3(0, 0, bed.p.x[i][2] > 0 ? -2 * v : -v);
    }
    rec.Observe(bed.p, bed.index_of, t, -v * t);
  }
  rec.Finish(bed.p, bed.index_of);
  StudyResult res;
  rec.Summarise(&res);
  EXPECT_FALSE(res.window.shortened);
  const double sphere = 4.0 / 3.0 * std::acos(-1.0) * r * r * r;
  const double phi = 6 * sphere / (0.5 * 0.1 * 0.05);
  const double plug = v / kK * 0.5 * 0.1 * phi;  // [m^3/s] physical
  // Counted from the observation before t = 10 s simulated to t = 90 s.
  const double counted = 16 * 6 * sphere / ((90.0 - 10.0 + kDt) * kK);
  ASSERT_EQ(res.flux.size(), 4u);
  for (const FluxCheck& f : res.flux) {
    SCOPED_TRACE("plane z = " + std::to_string(f.z));
    EXPECT_NEAR(f.measured / counted, 1.0, 1e-12);
    EXPECT_NEAR(f.measured / plug, 1.0, 0.004) << "16 crossings counted over 80.25 s, the plug's 80 s";
    EXPECT_NEAR(f.expected / f.measured, 1.0, 1e-9) << "the same solids";
    EXPECT_NEAR(f.relative_error, 0.0, 1e-9);
  }
}

TEST(DischargeRecorderTest, RestoredStateContinuesBitwise) {
  ExpectResumedBitwise(60);   // inside the window, before the surface falls below
  ExpectResumedBitwise(100);  // after: the window's end is part of the state
}

}  // namespace
}  // namespace hxdem
