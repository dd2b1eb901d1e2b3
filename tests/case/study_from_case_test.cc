// StudyConfigFromCase: the case's values, defaults and tube layout arrive in
// the engine's StudyConfig.
#include "server/runner/study_from_case.h"

#include <algorithm>
#include <atomic>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "hxdem/case/case_file.h"

namespace hxdem::server {
namespace {

hxdem::v1::Case Load(const std::string& name) {
  const std::string path = std::string(HXDEM_SOURCE_DIR) + "/cases/" + name;
  casefile::CaseOrViolations c = casefile::LoadCaseFile(path);
  EXPECT_TRUE(c.ok()) << casefile::FormatViolations(c.error());
  return c.ok() ? std::move(c).value() : hxdem::v1::Case{};
}

const NamedArea* Find(const std::vector<NamedArea>& areas, const std::string& name) {
  auto it = std::find_if(areas.begin(), areas.end(), [&](const NamedArea& a) { return a.name == name; });
  return it == areas.end() ? nullptr : &*it;
}

TEST(StudyConfigFromCase, PaperCase) {
  const StudyConfig s = StudyConfigFromCase(Load("paper.json"));
  EXPECT_DOUBLE_EQ(s.width, 3.0);
  EXPECT_DOUBLE_EQ(s.height, 0.81);
  EXPECT_DOUBLE_EQ(s.depth, 0.20);
  EXPECT_TRUE(s.periodic_depth);
  EXPECT_DOUBLE_EQ(s.fill_height, 1.81);
  EXPECT_DOUBLE_EQ(s.baffle_speed, 6e-4);
  EXPECT_DOUBLE_EQ(s.time_scale, 100);
  ASSERT_EQ(s.sizes.size(), 1u);
  EXPECT_DOUBLE_EQ(s.sizes[0].diameter, 0.04);
  EXPECT_NEAR(s.tracer_z0, 0.77, 1e-12);  // one diameter below the inlet
  EXPECT_DOUBLE_EQ(s.tracer_z1, 0.81);

  ASSERT_EQ(s.tubes.size(), 6u);
  EXPECT_DOUBLE_EQ(s.tubes[0].x, 1.005);
  EXPECT_DOUBLE_EQ(s.tubes[0].z, 0.135);
  EXPECT_DOUBLE_EQ(s.tubes[1].x, 1.995);
  EXPECT_DOUBLE_EQ(s.tubes[5].z, 0.675);
  EXPECT_DOUBLE_EQ(s.tubes[3].radius, 0.06);

  const auto& m = s.materials;
  EXPECT_DOUBLE_EQ(m.material(s.particle_material).density, 1000);
  EXPECT_DOUBLE_EQ(m.material(s.wall_material).shear_modulus, 7e10);
  EXPECT_DOUBLE_EQ(m.pair(s.particle_material, s.particle_material).friction, 0.6);
  EXPECT_DOUBLE_EQ(m.pair(s.particle_material, s.wall_material).friction, 0.4);
  EXPECT_DOUBLE_EQ(m.pair(s.wall_material, s.particle_material).friction, 0.4);  // symmetric
  EXPECT_DOUBLE_EQ(m.pair(s.particle_material, s.wall_material).rolling_friction, 0.05);

  EXPECT_EQ(s.rt_bin_edges.size(), 10u);
  EXPECT_EQ(s.rt_bin_labels.size(), 9u);
  EXPECT_EQ(s.pattern_times_physical.size(), 5u);
  EXPECT_EQ(s.contact.rolling_model, RollingModel::kCdt);
  EXPECT_EQ(s.contact.restitution_mode, RestitutionMode::kAttractiveTail);
  EXPECT_DOUBLE_EQ(s.surface_margin, 0.08) << "default: 2 mean diameters";

  // Default regions of REPRODUCTION.md: MFRC between the two FARs.
  const NamedArea* mfrc = Find(s.regions, "MFRC");
  ASSERT_NE(mfrc, nullptr) << "DefaultRegions gave no MFRC";
  ASSERT_FALSE(mfrc->rects.empty());
  EXPECT_NEAR(mfrc->rects[0].x0, 1.105, 1e-9);
  EXPECT_NEAR(mfrc->rects[0].x1, 1.895, 1e-9);
  EXPECT_FALSE(s.voidage_areas.empty());

  const Status guard = CheckStudyConfig(s);
  EXPECT_TRUE(guard.ok()) << guard.message();
}

TEST(StudyConfigFromCase, QuickCaseIsAcceptedByTheEngine) {
  const hxdem::v1::Case quick = Load("quick.json");
  const StudyConfig s = StudyConfigFromCase(quick);
  EXPECT_EQ(s.tubes.size(), 3u);
  // K as the case file states it (cases/quick.json is tuned by hand).
  EXPECT_GT(quick.time_scale(), 1.0);
  EXPECT_DOUBLE_EQ(s.time_scale, quick.time_scale());
  const Status guard = CheckStudyConfig(s);
  EXPECT_TRUE(guard.ok()) << guard.message();
}

TEST(StudyConfigFromCase, StaggeredGridShiftsOddRows) {
  hxdem::v1::Case c;
  auto* g = c.mutable_tube_grid();
  g->add_column_x(1.0);
  g->add_column_x(2.0);
  for (double z : {0.135, 0.405, 0.675}) g->add_row_z(z);
  g->set_diameter(0.12);
  g->set_staggered(true);
  const StudyConfig s = StudyConfigFromCase(c);
  ASSERT_EQ(s.tubes.size(), 6u);
  EXPECT_DOUBLE_EQ(s.tubes[0].x, 1.0);  // row 0 in place
  EXPECT_DOUBLE_EQ(s.tubes[2].x, 1.5);  // row 1 shifted by half the pitch
  EXPECT_DOUBLE_EQ(s.tubes[3].x, 2.5);
  EXPECT_DOUBLE_EQ(s.tubes[4].x, 1.0);  // row 2 in place
  EXPECT_DOUBLE_EQ(s.tubes[2].z, 0.405);
}

TEST(StudyConfigFromCase, ExplicitValuesAreKept) {
  hxdem::v1::Case c;
  auto* dist = c.mutable_particles()->mutable_distribution();
  auto* a = dist->add_classes();
  a->set_diameter(0.04), a->set_number_fraction(0.7);
  auto* b = dist->add_classes();
  b->set_diameter(0.03), b->set_number_fraction(0.3);
  auto* band = c.mutable_tracer()->mutable_z_band();
  band->set_z0(0.5), band->set_z1(0.6);
  c.mutable_numerics()->set_rolling_model(hxdem::v1::ROLLING_MODEL_EPSD);
  c.mutable_numerics()->set_restitution_mode(hxdem::v1::RESTITUTION_MODE_CLIPPED);
  c.mutable_numerics()->set_seed(42);
  auto* region = c.mutable_analysis()->add_regions();
  region->set_name("left half");
  auto* r = region->add_rects();
  r->set_x0(0), r->set_x1(1.5), r->set_z0(0), r->set_z1(0.81);
  auto* t = c.add_tubes();
  t->set_x(1.5), t->set_z(0.4), t->set_diameter(0.1);
  c.mutable_analysis()->set_surface_margin(0.15);

  const StudyConfig s = StudyConfigFromCase(c);
  EXPECT_DOUBLE_EQ(s.surface_margin, 0.15);
  ASSERT_EQ(s.sizes.size(), 2u);
  EXPECT_DOUBLE_EQ(s.sizes[1].diameter, 0.03);
  EXPECT_DOUBLE_EQ(s.sizes[1].number_fraction, 0.3);
  EXPECT_DOUBLE_EQ(s.tracer_z0, 0.5);
  EXPECT_DOUBLE_EQ(s.tracer_z1, 0.6);
  EXPECT_EQ(s.contact.rolling_model, RollingModel::kEpsd);
  EXPECT_EQ(s.contact.restitution_mode, RestitutionMode::kClipped);
  EXPECT_EQ(s.seed, 42u);
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].name, "left half");
  EXPECT_DOUBLE_EQ(s.regions[0].rects[0].x1, 1.5);
  ASSERT_EQ(s.tubes.size(), 1u);
  EXPECT_DOUBLE_EQ(s.tubes[0].radius, 0.05);
}

// settle.maxSpeed replaces the K-scaled limit; absent, the fraction rule holds.
TEST(StudyConfigFromCase, SettleMaxSpeedIsAnAbsoluteLimitIndependentOfK) {
  hxdem::v1::Case c = Load("quick.json");  // K = 1000, speed 6e-4 m/s, fraction 0.5
  EXPECT_DOUBLE_EQ(SettleSpeedLimit(StudyConfigFromCase(c)), 0.5 * 6e-4 * 1000);
  c.mutable_settle()->set_max_speed(0.03);
  EXPECT_DOUBLE_EQ(SettleSpeedLimit(StudyConfigFromCase(c)), 0.03);
  c.set_time_scale(100);
  EXPECT_DOUBLE_EQ(SettleSpeedLimit(StudyConfigFromCase(c)), 0.03);
  c.mutable_settle()->set_max_speed(-1.0);
  bool named = false;
  for (const auto& v : casefile::ValidateCase(c, casefile::Limits{})) named |= v.field == "settle.maxSpeed";
  EXPECT_TRUE(named) << "a negative settle.maxSpeed must be refused by name";
}

TEST(StudyConfigFromCase, EveryRollingModelMapsToItsEngineModel) {
  const std::pair<hxdem::v1::RollingModel, RollingModel> map[] = {
      {hxdem::v1::ROLLING_MODEL_CONSTANT_TORQUE, RollingModel::kConstantTorque},
      {hxdem::v1::ROLLING_MODEL_CONSTANT_TORQUE_LITERAL, RollingModel::kConstantTorqueLiteral},
      {hxdem::v1::ROLLING_MODEL_CDT, RollingModel::kCdt},
      {hxdem::v1::ROLLING_MODEL_EPSD, RollingModel::kEpsd},
      {hxdem::v1::ROLLING_MODEL_NONE, RollingModel::kNone},
  };
  for (const auto& [proto_model, engine_model] : map) {
    hxdem::v1::Case c = Load("quick.json");
    c.mutable_numerics()->set_rolling_model(proto_model);
    EXPECT_EQ(StudyConfigFromCase(c).contact.rolling_model, engine_model)
        << hxdem::v1::RollingModel_Name(proto_model);
  }
}

// One set of defaults: an empty case means the engine's default study. The
// areas are the one derived difference: an empty list means "none" to the
// engine and "the default areas" to a case, so the expected config gets
// DefaultRegions/DefaultVoidageAreas of the default geometry (BL = 2 d,
// FAR = tube radius + d = d without tubes; case.proto).
TEST(StudyConfigFromCase, EmptyCaseIsTheEngineDefault) {
  StudyConfig expected;
  const double d = expected.sizes[0].diameter;
  expected.regions = DefaultRegions(expected, 2.0 * d, d);
  expected.voidage_areas = DefaultVoidageAreas(expected);
  const StudyConfig s = StudyConfigFromCase(hxdem::v1::Case{});
  EXPECT_TRUE(s == expected) << "a default in proto/case/case_defaults.cc differs from "
                                "engine/include/hxdem/study.h (or MaterialTable::PaperDefaults)";
  // The fields most likely to drift, named so a failure says which.
  EXPECT_EQ(s.materials, expected.materials);
  EXPECT_EQ(s.sizes, expected.sizes);
  EXPECT_EQ(s.tracer_z0, expected.tracer_z0);
  EXPECT_EQ(s.contact, expected.contact);
  EXPECT_EQ(s.max_particles, expected.max_particles);
}

// The particles the engine's fill makes, observed: RunStudy reports the count
// once the bed is filled; the run is stopped as settling begins.
int64_t EngineFillCount(const StudyConfig& config) {
  std::atomic<bool> stop{false};
  int64_t particles = -1;
  const ProgressObserver observer = [&](const Progress& p) {
    if (p.phase == Phase::kSettling) {
      particles = p.particles;
      stop = true;
    }
  };
  Result<StudyResult> r = RunStudy(config, observer, &stop);
  EXPECT_FALSE(r.ok());
  if (!r.ok() && r.status().code() != Status::Code::kCancelled) return -1;
  return particles;
}

// A small bed (a few hundred particles) with `tubes` tubes of 0.12 m.
hxdem::v1::Case SmallBed(double width, double fill_height, int tubes) {
  hxdem::v1::Case c;
  c.mutable_exchanger()->set_width(width);
  c.mutable_exchanger()->set_depth(0.1);
  c.mutable_exchanger()->set_fill_height(fill_height);
  c.mutable_numerics()->set_threads(1);
  auto* g = c.mutable_tube_grid();
  for (int k = 0; k < tubes; ++k) g->add_column_x(width * (k + 1) / (tubes + 1));
  if (tubes > 0) g->add_row_z(0.4), g->set_diameter(0.12);
  return c;
}

// One home for the fill count: the validator's estimate is the engine's count,
// by formula (hxdem::FillCount) and by the particles the fill actually makes.
TEST(StudyConfigFromCase, EstimateIsTheEngineFillCount) {
  struct Named {
    const char* name;
    hxdem::v1::Case c;
  };
  hxdem::v1::Case poly = SmallBed(0.5, 0.9, 1);
  auto* dist = poly.mutable_particles()->mutable_distribution();
  auto* a = dist->add_classes();
  a->set_diameter(0.04), a->set_number_fraction(0.6);
  auto* b = dist->add_classes();
  b->set_diameter(0.03), b->set_number_fraction(0.4);
  const std::vector<Named> cases = {
      {"paper.json", Load("paper.json")},
      {"quick.json", Load("quick.json")},
      {"defaults", hxdem::v1::Case{}},
      {"small, no tubes", SmallBed(0.4, 0.85, 0)},
      {"small, two tubes", SmallBed(0.6, 0.85, 2)},
      {"polydisperse", poly},
  };
  for (const Named& n : cases) {
    EXPECT_EQ(casefile::EstimateParticleCount(n.c), FillCount(StudyConfigFromCase(n.c))) << n.name;
  }
  for (const Named& n : {cases[3], cases[4], cases[5]}) {  // small enough to fill here
    EXPECT_EQ(EngineFillCount(StudyConfigFromCase(n.c)), casefile::EstimateParticleCount(n.c)) << n.name;
  }
}

// The default surface margin is 2 mean diameters, or half the fill's head
// room above the inlet where that is less (a default that always validates).
TEST(StudyConfigFromCase, SurfaceMarginDefaultFitsTheFill) {
  EXPECT_DOUBLE_EQ(StudyConfigFromCase(SmallBed(0.6, 1.3, 1)).surface_margin, 0.08);
  const hxdem::v1::Case low = SmallBed(0.6, 0.85, 1);  // 0.04 m above the 0.81 m inlet
  EXPECT_NEAR(StudyConfigFromCase(low).surface_margin, 0.02, 1e-12);
  EXPECT_TRUE(casefile::ValidateCase(low, casefile::Limits{}).empty())
      << casefile::FormatViolations(casefile::ValidateCase(low, casefile::Limits{}));
}

// A case at the limit passes validation and the engine accepts it; one
// particle over, both refuse it.
TEST(StudyConfigFromCase, CaseAtTheParticleLimitPassesBothOrNeither) {
  const hxdem::v1::Case c = SmallBed(0.6, 0.85, 2);
  const int64_t n = casefile::EstimateParticleCount(c);
  ASSERT_GT(n, 100);
  casefile::Limits at_limit;
  at_limit.max_particles = n;
  EXPECT_TRUE(casefile::ValidateCase(c, at_limit).empty()) << casefile::FormatViolations(casefile::ValidateCase(c, at_limit));
  StudyConfig config = StudyConfigFromCase(c);
  config.max_particles = n;
  EXPECT_EQ(EngineFillCount(config), n);

  casefile::Limits below = at_limit;
  below.max_particles = n - 1;
  EXPECT_FALSE(casefile::ValidateCase(c, below).empty());
  config.max_particles = n - 1;
  Result<StudyResult> refused = RunStudy(config, nullptr, nullptr);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("max_particles"), std::string::npos) << refused.status().message();
}

}  // namespace
}  // namespace hxdem::server
