// StudyConfigFromCase: the case's values, defaults and tube layout arrive in
// the engine's StudyConfig.
#include "runner/study_from_case.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "hxdem/case/case_file.h"

namespace hxdem::server {
namespace {

hxdem::v1::Case Load(const std::string& name) {
  hxdem::v1::Case c;
  std::vector<casefile::Violation> errors;
  const std::string path = std::string(HXDEM_SOURCE_DIR) + "/cases/" + name;
  EXPECT_TRUE(casefile::LoadCaseFile(path, &c, &errors)) << casefile::FormatViolations(errors);
  return c;
}

std::string Lines(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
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
  EXPECT_EQ(s.contact.rolling_model, RollingModel::kConstantTorque);
  EXPECT_EQ(s.contact.restitution_mode, RestitutionMode::kAttractiveTail);

  // Default regions of REPRODUCTION.md: MFRC between the two FARs.
  const NamedArea* mfrc = Find(s.regions, "MFRC");
  ASSERT_NE(mfrc, nullptr) << "DefaultRegions gave no MFRC";
  ASSERT_FALSE(mfrc->rects.empty());
  EXPECT_NEAR(mfrc->rects[0].x0, 1.105, 1e-9);
  EXPECT_NEAR(mfrc->rects[0].x1, 1.895, 1e-9);
  EXPECT_FALSE(s.voidage_areas.empty());

  const auto problems = CheckStudyConfig(s);
  EXPECT_TRUE(problems.empty()) << Lines(problems);
}

TEST(StudyConfigFromCase, QuickCaseIsAcceptedByTheEngine) {
  const hxdem::v1::Case quick = Load("quick.json");
  const StudyConfig s = StudyConfigFromCase(quick);
  EXPECT_EQ(s.tubes.size(), 3u);
  // K as the case file states it (cases/quick.json is tuned by hand).
  EXPECT_GT(quick.time_scale(), 1.0);
  EXPECT_DOUBLE_EQ(s.time_scale, quick.time_scale());
  const auto problems = CheckStudyConfig(s);
  EXPECT_TRUE(problems.empty()) << Lines(problems);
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

  const StudyConfig s = StudyConfigFromCase(c);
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

}  // namespace
}  // namespace hxdem::server
