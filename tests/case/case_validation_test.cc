// ValidateCase: each bad case names the field and says what is wrong.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hxdem/case/case_file.h"
#include "hxdem/common/bed_formulas.h"
#include "tests/case/small_case.h"

namespace hxdem::casefile {
namespace {

std::vector<Violation> Validate(const hxdem::v1::Case& c) { return ValidateCase(c, Limits{}); }

// The violations for `field`, joined, or "" when there is none.
std::string For(const std::vector<Violation>& vs, const std::string& field) {
  std::string text;
  for (const auto& v : vs) {
    if (v.field == field) text += v.description + "\n";
  }
  return text;
}

#define EXPECT_VIOLATION(vs, field, phrase)                                              \
  do {                                                                                   \
    const std::string text_ = For(vs, field);                                            \
    EXPECT_NE(text_.find(phrase), std::string::npos)                                     \
        << "no violation of " << (field) << " containing \"" << (phrase) << "\"; got:\n" \
        << FormatViolations(vs);                                                         \
  } while (0)

TEST(ValidateCase, SmallCaseIsValid) {
  const auto vs = Validate(SmallCase());
  EXPECT_TRUE(vs.empty()) << FormatViolations(vs);
}

TEST(ValidateCase, EmptyCaseIsThePaperBoxWithoutTubes) {
  // {} is the paper's box without tubes at K = 1: ~1,700 s physical at dt
  // 4.3e-5 s plus 10 s settling is ~4e7 steps, within the 5e7 limit.
  const auto vs = Validate(hxdem::v1::Case());
  EXPECT_TRUE(vs.empty()) << FormatViolations(vs);
}

TEST(ValidateCase, OverlappingTubes) {
  auto c = SmallCase();
  c.clear_tube_grid();
  auto* a = c.add_tubes();
  a->set_x(0.3), a->set_z(0.3), a->set_diameter(0.12);
  auto* b = c.add_tubes();
  b->set_x(0.35), b->set_z(0.32), b->set_diameter(0.12);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "tubes[1]", "overlaps tubes[0]");
  EXPECT_EQ(vs.size(), 1u) << FormatViolations(vs);
}

TEST(ValidateCase, OverlappingGridRows) {
  auto c = SmallCase();
  c.mutable_tube_grid()->set_row_z(1, 0.2);  // 0.065 m above row 0, diameter 0.12 m
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "tubeGrid", "overlaps tubeGrid row 0 column 0");
}

TEST(ValidateCase, TubeCrossesRightWall) {
  auto c = SmallCase();
  c.clear_tube_grid();
  c.mutable_exchanger()->set_width(3.0);
  c.mutable_exchanger()->set_depth(0.2);
  c.set_time_scale(100);
  for (int i = 0; i < 3; ++i) {
    auto* t = c.add_tubes();
    t->set_x(0.5 + i), t->set_z(0.4), t->set_diameter(0.12);
  }
  auto* t = c.add_tubes();
  t->set_x(2.95), t->set_z(0.2), t->set_diameter(0.12);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "tubes[3]",
                   "centre x=2.95 m with radius 0.06 m crosses the right wall at x=3.0 m");
}

TEST(ValidateCase, TubeOutsideTheBoxCrossesOutletAndInlet) {
  auto c = SmallCase();
  c.mutable_tube_grid()->set_row_z(0, 0.03);   // bottom at -0.03 m
  c.mutable_tube_grid()->set_row_z(2, 0.80);   // top at 0.86 m, inlet at 0.81 m
  c.mutable_tube_grid()->set_column_x(0, -0.5);  // outside to the left
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "tubeGrid.rowZ[0]", "crosses the outlet at z=0.0 m");
  EXPECT_VIOLATION(vs, "tubeGrid.rowZ[2]", "crosses the inlet at z=0.81 m");
  EXPECT_VIOLATION(vs, "tubeGrid.columnX[0]", "crosses the left wall");
}

TEST(ValidateCase, NegativeSize) {
  auto c = SmallCase();
  c.mutable_exchanger()->set_width(-0.6);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "exchanger.width", "must be > 0 m, got -0.6 m");
}

TEST(ValidateCase, ZeroSize) {
  auto c = SmallCase();
  c.mutable_particles()->set_diameter(0.0);
  c.mutable_tube_grid()->set_diameter(0.0);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "particles.diameter", "must be > 0 m, got 0.0 m");
  EXPECT_VIOLATION(vs, "tubeGrid.diameter", "must be > 0 m");
}

TEST(ValidateCase, RestitutionZeroAndAboveOne) {
  auto c = SmallCase();
  c.mutable_materials()->mutable_particle_particle()->set_restitution(0.0);
  c.mutable_materials()->mutable_particle_wall()->set_restitution(1.2);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "materials.particleParticle.restitution", "must lie in (0, 1], got 0.0");
  EXPECT_VIOLATION(vs, "materials.particleWall.restitution", "must lie in (0, 1], got 1.2");
}

TEST(ValidateCase, NegativeFrictionAndRollingFriction) {
  auto c = SmallCase();
  c.mutable_materials()->mutable_particle_wall()->set_friction(-0.1);
  c.mutable_materials()->mutable_particle_particle()->set_rolling_friction(-0.01);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "materials.particleWall.friction", "must be >= 0, got -0.1");
  EXPECT_VIOLATION(vs, "materials.particleParticle.rollingFriction", "must be >= 0");
}

TEST(ValidateCase, PoissonOutOfRange) {
  auto c = SmallCase();
  c.mutable_materials()->mutable_wall()->set_poisson(0.5);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "materials.wall.poisson", "(-1, 0.5)");
}

TEST(ValidateCase, BedTooSmallForOneParticle) {
  auto c = SmallCase();
  c.clear_tube_grid();
  c.mutable_exchanger()->set_width(0.03);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "exchanger.width", "less than one particle diameter");
}

TEST(ValidateCase, PeriodicDepthBelowMinimumImage) {
  auto c = SmallCase();
  c.mutable_exchanger()->set_depth(0.06);
  auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "exchanger.depth", "minimum-image");
  c.mutable_exchanger()->set_periodic_depth(false);  // walls instead: fine
  vs = Validate(c);
  EXPECT_TRUE(For(vs, "exchanger.depth").empty()) << FormatViolations(vs);
}

TEST(ValidateCase, TimeScaleBelowOne) {
  auto c = SmallCase();
  c.set_time_scale(0.5);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "timeScale", "must be >= 1");
}

TEST(ValidateCase, DtFractionOutOfRange) {
  auto c = SmallCase();
  c.mutable_numerics()->set_dt_fraction(1.5);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "numerics.dtFraction", "(0, 1]");
}

TEST(ValidateCase, FillBelowInletAndTracerOutsideBed) {
  auto c = SmallCase();
  c.mutable_exchanger()->set_fill_height(0.7);
  c.mutable_tube_grid()->clear_row_z();
  c.mutable_tube_grid()->add_row_z(0.3);
  auto* band = c.mutable_tracer()->mutable_z_band();
  band->set_z0(0.6);
  band->set_z1(0.8);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "exchanger.fillHeight", "below the inlet");
  EXPECT_VIOLATION(vs, "tracer.zBand", "outside the bed");
}

TEST(ValidateCase, SizeFractionsMustSumToOne) {
  auto c = SmallCase();
  auto* dist = c.mutable_particles()->mutable_distribution();
  auto* a = dist->add_classes();
  a->set_diameter(0.04), a->set_number_fraction(0.5);
  auto* b = dist->add_classes();
  b->set_diameter(0.03), b->set_number_fraction(0.4);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "particles.distribution.classes", "sum to 0.9");
}

TEST(ValidateCase, AbsurdParticleCountCarriesTheEstimate) {
  auto c = SmallCase();
  c.mutable_exchanger()->set_width(30.0);
  c.mutable_exchanger()->set_depth(2.0);
  c.set_time_scale(1000);
  const int64_t n = EstimateParticleCount(c);
  ASSERT_GT(n, 1'000'000);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "exchanger", "would make about");
  EXPECT_VIOLATION(vs, "exchanger", "the limit is 200,000");
  EXPECT_VIOLATION(vs, "exchanger", "--max-particles");
  // The message carries the estimate with thousands separators.
  std::string digits = std::to_string(n);
  std::string grouped;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) grouped += ',';
    grouped += digits[i];
  }
  EXPECT_VIOLATION(vs, "exchanger", grouped);
}

TEST(ValidateCase, TooManyStepsAtNoTimeScale) {
  auto c = SmallCase();
  c.set_time_scale(1.0);
  c.mutable_numerics()->set_dt_fraction(0.05);  // 4x the steps of the default
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "timeScale", "time steps");
  EXPECT_VIOLATION(vs, "timeScale", "--max-steps");
  EXPECT_GT(EstimateStepCount(c), 50'000'000);
}

// A poured fill (fill.mode): its side walls must hold the insertion layer
// above a loosely poured bed, its insertion speed must be a pour, and its
// pour time counts in the step estimate.
TEST(ValidateCase, PouredFillNeedsWallsAboveItsInsertionLayer) {
  auto c = SmallCase();
  c.mutable_fill()->set_mode(hxdem::v1::FILL_MODE_POURED);
  EXPECT_TRUE(Validate(c).empty()) << FormatViolations(Validate(c));  // wallTop 0: automatic
  // Fill to 1.3 m at 0.6, room for 0.4: 1.95 m, and 4.5 d = 0.18 m above it.
  c.mutable_exchanger()->set_wall_top(2.0);
  auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "exchanger.wallTop", "a poured fill needs side walls up to z=2.13 m");
  EXPECT_VIOLATION(vs, "exchanger.wallTop", "raise wallTop to at least 2.13 m or set it to 0");
  c.mutable_exchanger()->set_wall_top(2.13);
  EXPECT_TRUE(Validate(c).empty()) << FormatViolations(Validate(c));
  c.mutable_fill()->set_mode(hxdem::v1::FILL_MODE_LATTICE);
  c.mutable_exchanger()->set_wall_top(1.5);  // a lattice fill raises the walls itself
  EXPECT_TRUE(Validate(c).empty()) << FormatViolations(Validate(c));
}

TEST(ValidateCase, InsertionSpeedMustBeAPour) {
  auto c = SmallCase();
  c.mutable_fill()->set_mode(hxdem::v1::FILL_MODE_POURED);
  for (double v : {-0.1, 5.5}) {
    c.mutable_fill()->set_insertion_speed(v);
    EXPECT_VIOLATION(Validate(c), "fill.insertionSpeed", "must lie in [0, 5.0] m/s");
  }
  c.mutable_fill()->set_insertion_speed(0.0);
  EXPECT_TRUE(Validate(c).empty()) << FormatViolations(Validate(c));
  const CaseOrViolations parsed = ParseCaseJson(R"({"fill": {"mode": 7}})");
  ASSERT_TRUE(parsed.ok()) << FormatViolations(parsed.error());
  EXPECT_VIOLATION(Validate(*parsed), "fill.mode", "7 is not a FillMode");
}

TEST(EstimateStepCount, APourAddsItsBatchesTimesTheBatchPeriod) {
  auto c = SmallCase();
  const int64_t lattice = EstimateStepCount(c);
  c.mutable_fill()->set_mode(hxdem::v1::FILL_MODE_POURED);
  const int64_t poured = EstimateStepCount(c);
  // 1,603 spheres of 40 mm in batches of 0.25 x 0.6 x 0.12 x 0.16 m^3 / (pi/6 d^3)
  // = 85; 19 batches, one every (sqrt(0.5^2 + 2 g 0.18) - 0.5) / g = 0.1474 s: 2.80 s
  // of dt = 0.2 x the Rayleigh time (4.29e-5 s): about 65,000 steps.
  const double dt = 0.2 * bed::RayleighTime(0.02, 1000.0, 1e8, 0.3);
  const double period = (std::sqrt(0.25 + 2 * 9.81 * 0.18) - 0.5) / 9.81;
  EXPECT_NEAR(static_cast<double>(poured - lattice), 19 * period / dt, 2.0);
  EXPECT_GT(poured - lattice, 60000);
}

// numerics.replicas: at least one run, at most kMaxReplicas; the last
// replica's seed must fit; and the step estimate and limit count every
// replica (they run one after another), the memory estimate one run.
TEST(ValidateCase, ReplicasAreBoundedAndTheirStepsCount) {
  hxdem::v1::Case c = SmallCase();
  for (int bad : {0, -1, kMaxReplicas + 1}) {
    c.mutable_numerics()->set_replicas(bad);
    const auto vs = Validate(c);
    EXPECT_VIOLATION(vs, "numerics.replicas", "must lie in [1, 100]");
    EXPECT_VIOLATION(vs, "numerics.replicas", "got " + std::to_string(bad));
  }
  for (int good : {1, 3, kMaxReplicas}) {
    c.mutable_numerics()->set_replicas(good);
    EXPECT_TRUE(For(Validate(c), "numerics.replicas").empty()) << good;
  }
  c.mutable_numerics()->set_replicas(3);
  c.mutable_numerics()->set_seed(UINT64_MAX - 1);
  EXPECT_VIOLATION(Validate(c), "numerics.seed", "does not fit in 64 bits");
  c.mutable_numerics()->set_seed(UINT64_MAX - 2);
  EXPECT_TRUE(For(Validate(c), "numerics.seed").empty());

  hxdem::v1::Case one = SmallCase();
  hxdem::v1::Case three = SmallCase();
  three.mutable_numerics()->set_replicas(3);
  EXPECT_EQ(EstimateStepCount(three), 3 * EstimateStepCount(one));
  EXPECT_EQ(EstimatePeakMemory(three).bytes, EstimatePeakMemory(one).bytes);
  // A step limit that two runs fit: three replicas are refused.
  Limits limits;
  limits.max_steps = 2 * EstimateStepCount(one);
  EXPECT_TRUE(For(ValidateCase(one, limits), "timeScale").empty());
  const auto vs = ValidateCase(three, limits);
  EXPECT_VIOLATION(vs, "timeScale", "3 replicas of");
  EXPECT_VIOLATION(vs, "timeScale", "run fewer numerics.replicas");
}

TEST(ValidateCase, NonFiniteNumbersAreReported) {
  const CaseOrViolations c = ParseCaseJson(R"({"exchanger": {"width": "NaN"}, "timeScale": 300})");
  ASSERT_TRUE(c.ok()) << FormatViolations(c.error());
  const auto vs = Validate(*c);
  EXPECT_VIOLATION(vs, "exchanger.width", "finite");
}

TEST(ValidateCase, ManyFaultsAreAllReturned) {
  auto c = SmallCase();
  c.mutable_exchanger()->set_height(-1.0);
  c.mutable_materials()->mutable_particle_particle()->set_restitution(1.5);
  c.mutable_materials()->mutable_particle_wall()->set_friction(-1.0);
  c.set_time_scale(0.1);
  c.mutable_numerics()->set_dt_fraction(0.0);
  c.mutable_baffle()->set_speed(0.0);
  c.mutable_analysis()->add_rt_bin_edges(0.3);
  c.mutable_analysis()->add_rt_bin_edges(0.1);
  const auto vs = Validate(c);
  for (const char* field : {"exchanger.height", "materials.particleParticle.restitution",
                            "materials.particleWall.friction", "timeScale", "numerics.dtFraction",
                            "baffle.speed", "analysis.rtBinEdges[1]"}) {
    EXPECT_FALSE(For(vs, field).empty()) << "missing " << field << " in:\n" << FormatViolations(vs);
  }
  EXPECT_GE(vs.size(), 7u);
}

TEST(ValidateCase, ExplicitRegionsAreChecked) {
  auto c = SmallCase();
  auto* r = c.mutable_analysis()->add_regions();
  r->set_name("BL");
  auto* rect = r->add_rects();
  rect->set_x0(0.1), rect->set_x1(0.0), rect->set_z0(0), rect->set_z1(0.81);
  auto* dup = c.mutable_analysis()->add_regions();
  dup->set_name("BL");
  c.mutable_analysis()->set_boundary_layer_width(0.08);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "analysis.regions[0].rects[0]", "\"BL\": a rectangle needs x0 < x1");
  EXPECT_VIOLATION(vs, "analysis.regions[0].rects[0]", "swap x0 and x1");
  EXPECT_VIOLATION(vs, "analysis.regions[1].name", "used twice");
  EXPECT_VIOLATION(vs, "analysis.regions[1].rects", "at least one rectangle");
  EXPECT_VIOLATION(vs, "analysis.boundaryLayerWidth", "default regions only");
}

// A region or voidage area of zero width or height encloses nothing: refused,
// naming the area and the fix, never run to report a number for it.
TEST(ValidateCase, RectanglesWithoutAreaAreRefusedByName) {
  auto c = SmallCase();
  auto* r = c.mutable_analysis()->add_regions();
  r->set_name("MFRL");
  auto* rect = r->add_rects();
  rect->set_x0(0.08), rect->set_x1(0.08), rect->set_z0(0), rect->set_z1(0.2);
  auto* v = c.mutable_analysis()->add_voidage_areas();
  v->set_name("under");
  auto* flat = v->add_rects();
  flat->set_x0(0.1), flat->set_x1(0.2), flat->set_z0(0.3), flat->set_z1(0.1);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "analysis.regions[0].rects[0]", "\"MFRL\"");
  EXPECT_VIOLATION(vs, "analysis.regions[0].rects[0]", "encloses no area: give it a width and a height");
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]", "\"under\"");
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]", "swap z0 and z1");
}

// An area reaching past a side wall would count space that holds no solids
// as voids: refused, naming the area, the wall and the bound to set. A
// bound off the wall by rounding only is accepted.
TEST(ValidateCase, AreasPastTheSideWallsAreRefusedByName) {
  auto c = SmallCase();
  const double w = c.exchanger().width();
  auto* v = c.mutable_analysis()->add_voidage_areas();
  v->set_name("beside the left tube");
  auto* past = v->add_rects();
  past->set_x0(-0.02), past->set_x1(0.06), past->set_z0(0.1), past->set_z1(0.2);
  auto* rounding = v->add_rects();
  rounding->set_x0(w - 0.05), rounding->set_x1(w + 1e-12), rounding->set_z0(0.1), rounding->set_z1(0.2);
  auto* r = c.mutable_analysis()->add_regions();
  r->set_name("all");
  auto* both = r->add_rects();
  both->set_x0(-0.1), both->set_x1(w + 0.1), both->set_z0(0), both->set_z1(0.2);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]", "\"beside the left tube\"");
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]", "reaches past the left wall");
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]", "set x0 >= 0");
  EXPECT_VIOLATION(vs, "analysis.regions[0].rects[0]", "past the side walls");
  EXPECT_VIOLATION(vs, "analysis.regions[0].rects[0]", "set x0 >= 0 and x1 <= 0.6 (cut it at the wall)");
  for (const auto& x : vs) EXPECT_NE(x.field, "analysis.voidageAreas[0].rects[1]") << x.description;
}

// A rectangle wholly inside a tube measures a place no solids can be:
// refused, naming the area, the tube and where to move it. One that only
// reaches into a tube is kept (the area measured leaves the tube out).
TEST(ValidateCase, AnAreaWhollyInsideATubeIsRefusedByName) {
  auto c = SmallCase();  // tubes of radius 0.06 m at x = 0.3 m, z = 0.135, 0.405, 0.675 m
  auto* v = c.mutable_analysis()->add_voidage_areas();
  v->set_name("in the tube");
  auto* inside = v->add_rects();
  inside->set_x0(0.28), inside->set_x1(0.32), inside->set_z0(0.39), inside->set_z1(0.42);
  auto* into = v->add_rects();  // reaches into the lowest tube from its right
  into->set_x0(0.33), into->set_x1(0.45), into->set_z0(0.1), into->set_z1(0.17);
  auto* r = c.mutable_analysis()->add_regions();
  r->set_name("tube core");
  auto* core = r->add_rects();
  core->set_x0(0.29), core->set_x1(0.31), core->set_z0(0.67), core->set_z1(0.68);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]", "\"in the tube\"");
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]",
                   "lies wholly inside tubeGrid row 1 column 0 (centre x=0.3, z=0.405 m, radius 0.06 m)");
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]", "move it outside the tube (beside it: x0 >= 0.36 or "
                                                            "x1 <= 0.24), or remove the rectangle");
  EXPECT_VIOLATION(vs, "analysis.regions[0].rects[0]", "wholly inside tubeGrid row 2 column 0");
  for (const auto& x : vs) EXPECT_NE(x.field, "analysis.voidageAreas[0].rects[1]") << x.description;
}

// Two rectangles of one area that overlap would count the spheres there
// twice: refused with the overlap and the fix. Rectangles that share an edge
// (the default areas' cut at a midpoint) are fine, and so is an overlap
// between different areas.
TEST(ValidateCase, OverlappingRectanglesOfOneAreaAreRefused) {
  auto c = SmallCase();
  auto* v = c.mutable_analysis()->add_voidage_areas();
  v->set_name("twice");
  auto* a = v->add_rects();
  a->set_x0(0.02), a->set_x1(0.12), a->set_z0(0.2), a->set_z1(0.3);
  auto* b = v->add_rects();
  b->set_x0(0.1), b->set_x1(0.2), b->set_z0(0.25), b->set_z1(0.35);
  auto* e = v->add_rects();  // shares rects[1]'s right edge
  e->set_x0(0.2), e->set_x1(0.23), e->set_z0(0.25), e->set_z1(0.35);
  auto* w = c.mutable_analysis()->add_voidage_areas();
  w->set_name("another");
  *w->add_rects() = *a;
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[1]",
                   "\"twice\": the rectangle overlaps rects[0] over x [0.1, 0.12], z [0.25, 0.3] m, which the "
                   "area would count twice: cut one of them at the other's edge");
  EXPECT_TRUE(For(vs, "analysis.voidageAreas[0].rects[2]").empty()) << FormatViolations(vs);
  EXPECT_TRUE(For(vs, "analysis.voidageAreas[1].rects[0]").empty()) << FormatViolations(vs);
  EXPECT_EQ(vs.size(), 1u) << FormatViolations(vs);
}

// The bed rests on the baffle (baffle.z0, 0 by default): a rectangle wholly
// below it would measure only the solids already discharged. Refused, naming
// the area and the bound; one reaching below is kept, and with the baffle
// starting lower (an outlet extension) the bed, and the areas, reach lower.
TEST(ValidateCase, AnAreaWhollyBelowTheBedIsRefusedByName) {
  auto c = SmallCase();
  auto* v = c.mutable_analysis()->add_voidage_areas();
  v->set_name("under the outlet");
  auto* under = v->add_rects();
  under->set_x0(0.1), under->set_x1(0.2), under->set_z0(-0.1), under->set_z1(-0.02);
  auto* across = v->add_rects();
  across->set_x0(0.3), across->set_x1(0.4), across->set_z0(-0.05), across->set_z1(0.05);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "analysis.voidageAreas[0].rects[0]",
                   "\"under the outlet\": the rectangle z [-0.1, -0.02] m lies wholly below the bed, which rests on "
                   "the baffle at z=0.0 m (baffle.z0): below it only discharged solids pass; move it up to z1 > 0.0, "
                   "or remove the rectangle");
  EXPECT_TRUE(For(vs, "analysis.voidageAreas[0].rects[1]").empty()) << FormatViolations(vs);
  c.mutable_exchanger()->set_outlet_extension(0.2);
  c.mutable_baffle()->set_z0(-0.15);
  const auto lower = Validate(c);
  EXPECT_TRUE(For(lower, "analysis.voidageAreas[0].rects[0]").empty()) << FormatViolations(lower);
}

TEST(ValidateCase, SurfaceMarginMustLeaveRoomBelowTheFill) {
  auto c = SmallCase();
  c.mutable_analysis()->set_surface_margin(-0.01);
  EXPECT_VIOLATION(Validate(c), "analysis.surfaceMargin", "must be >= 0 m, got -0.01");
  // The fill reaches fillHeight - height above the inlet: a margin that high
  // would leave no sample to average.
  const double head_room = c.exchanger().fill_height() - c.exchanger().height();
  c.mutable_analysis()->set_surface_margin(head_room);
  EXPECT_VIOLATION(Validate(c), "analysis.surfaceMargin", "so no sample would be averaged");
  c.mutable_analysis()->set_surface_margin(0.5 * head_room);
  EXPECT_TRUE(For(Validate(c), "analysis.surfaceMargin").empty());
}

TEST(ValidateCase, StaggeredSingleColumnNeedsOffset) {
  auto c = SmallCase();
  c.mutable_tube_grid()->set_staggered(true);
  auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "tubeGrid.staggerOffset", "staggerOffset");
  c.mutable_tube_grid()->set_stagger_offset(0.1);
  vs = Validate(c);
  EXPECT_TRUE(vs.empty()) << FormatViolations(vs);
}

// Issue 9: a numeric enum value with no name used to pass and silently act
// as the default model. From JSON and from a proto alike it is refused,
// naming the accepted values.
TEST(ValidateCase, UnknownEnumNumbersAreRefused) {
  const CaseOrViolations c = ParseCaseJson(R"({"numerics": {"rollingModel": 99}})");
  ASSERT_TRUE(c.ok()) << FormatViolations(c.error());
  auto vs = Validate(*c);
  EXPECT_VIOLATION(vs, "numerics.rollingModel", "99 is not a RollingModel: use one of ROLLING_MODEL_CONSTANT_TORQUE");
  EXPECT_EQ(For(vs, "numerics.rollingModel").find("UNSPECIFIED"), std::string::npos);

  hxdem::v1::Case p;
  p.mutable_numerics()->set_restitution_mode(static_cast<hxdem::v1::RestitutionMode>(-3));
  vs = Validate(p);
  EXPECT_VIOLATION(vs, "numerics.restitutionMode", "-3 is not a RestitutionMode");
  p.mutable_numerics()->set_restitution_mode(hxdem::v1::RESTITUTION_MODE_CLIPPED);
  EXPECT_TRUE(Validate(p).empty()) << FormatViolations(Validate(p));
}

// Issue 9: timeScale = 1e12 passed. The simulated baffle (speed x K) must
// stay at or below kMaxScaledBaffleSpeed (1 m/s), where the flow is dense.
TEST(ValidateCase, ATimeScaleThatLeavesTheDenseFlowRegimeIsRefused) {
  hxdem::v1::Case c = SmallCase();  // the default baffle speed, 6e-4 m/s
  c.set_time_scale(1e12);
  auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "timeScale", "timeScale 1e+12 moves the baffle at 6e+08 m/s in the simulation");
  EXPECT_VIOLATION(vs, "timeScale", "Use timeScale <= 1666.67 for this baffle speed");
  c.set_time_scale(2000);  // 1.2 m/s
  EXPECT_VIOLATION(Validate(c), "timeScale", "at 1.2 m/s");
  c.set_time_scale(1500);  // 0.9 m/s
  vs = Validate(c);
  EXPECT_TRUE(For(vs, "timeScale").empty()) << FormatViolations(vs);
  c.set_time_scale(1e4);
  c.mutable_baffle()->set_speed(6e-5);  // the rule is on the product
  vs = Validate(c);
  EXPECT_TRUE(For(vs, "timeScale").empty()) << FormatViolations(vs);
}

// Issue 9: maxPhysicalTime = 1e15 passed, because the step estimate assumes
// the tracers leave in about 1.25 H / v. A limit set in the case must fit
// the step limit by itself.
TEST(ValidateCase, AnExplicitMaxPhysicalTimeMustFitTheStepLimit) {
  hxdem::v1::Case c = SmallCase();
  c.mutable_stop()->set_max_physical_time(1e15);
  auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "stop.maxPhysicalTime", "a discharge that runs to 1e+15 s physical");
  EXPECT_VIOLATION(vs, "stop.maxPhysicalTime", "lower stop.maxPhysicalTime");
  c.mutable_stop()->set_max_physical_time(2000);
  vs = Validate(c);
  EXPECT_TRUE(For(vs, "stop.maxPhysicalTime").empty()) << FormatViolations(vs);
}

// Issue 9: 200,000 voidage areas, 200,000 pattern times and 2e9 tracked
// trajectories passed validation. Each list is bounded, and refused with one
// violation, not one per entry.
TEST(ValidateCase, ListsAndTrackedTrajectoriesAreBounded) {
  hxdem::v1::Case c = SmallCase();
  for (int i = 0; i < 200000; ++i) {
    c.mutable_output()->add_pattern_times(std::nan(""));  // would also be 200,000 non-finite values
    auto* area = c.mutable_analysis()->add_voidage_areas();
    area->set_name("a");  // then the number appended: "a" + a temporary draws GCC 12's -Wrestrict
    area->mutable_name()->append(std::to_string(i));
  }
  c.mutable_analysis()->set_tracked_trajectories(2000000000);
  const auto vs = Validate(c);
  EXPECT_VIOLATION(vs, "output.patternTimes", "lists 200,000 entries; at most 1,000");
  EXPECT_VIOLATION(vs, "analysis.voidageAreas", "lists 200,000 entries; at most 1,000");
  EXPECT_LT(vs.size(), 20u) << "one violation per list, not per entry";
  // Without the long lists the trajectory count is refused on its own.
  hxdem::v1::Case t = SmallCase();
  t.mutable_analysis()->set_tracked_trajectories(2000000000);
  EXPECT_VIOLATION(Validate(t), "analysis.trackedTrajectories", "2,000,000,000 recorded paths; at most 1,000");
}

// Issue 9: fieldDx = fieldDz = 2e-5 m on cases/quick.json passed validation
// and then took 24 GB before the OOM killer ended it. The peak-memory
// estimate refuses it, naming the field that drives it.
TEST(ValidateCase, APeakMemoryAboveTheLimitIsRefusedNamingItsDriver) {
  CaseOrViolations loaded = LoadCaseFile(std::string(HXDEM_SOURCE_DIR) + "/cases/quick.json");
  ASSERT_TRUE(loaded.ok()) << FormatViolations(loaded.error());
  hxdem::v1::Case& quick = *loaded;
  Limits limits;
  limits.max_job_memory = int64_t{8} << 30;  // 8 GiB, whatever this machine has
  EXPECT_TRUE(ValidateCase(quick, limits).empty()) << FormatViolations(ValidateCase(quick, limits));
  EXPECT_LT(EstimatePeakMemory(quick).bytes, int64_t{100} << 20);

  quick.mutable_analysis()->set_field_dx(2e-5);
  quick.mutable_analysis()->set_field_dz(2e-5);
  const MemoryEstimate m = EstimatePeakMemory(quick);
  EXPECT_EQ(m.driver, "analysis.fieldDx");
  EXPECT_GT(m.bytes, int64_t{16} << 30);  // ~1e9 cells x 4 x 8 B
  const auto vs = ValidateCase(quick, limits);
  EXPECT_VIOLATION(vs, "analysis.fieldDx", "MiB at its peak, most of it for analysis.fieldDx; the limit is 8,192 MiB");

  limits.max_job_memory = 1 << 20;  // 1 MiB: even the particles are too many
  EXPECT_VIOLATION(ValidateCase(SmallCase(), limits), "exchanger", "the limit is 1 MiB");
}

}  // namespace
}  // namespace hxdem::casefile
