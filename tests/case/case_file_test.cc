// Parsing, JSON round trip, hashing and estimates of the case library.
#include "hxdem/case/case_file.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hxdem/case/case_defaults.h"

namespace hxdem::casefile {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The violations of a case that must not parse; parsing it is a test failure.
std::vector<Violation> ParseFailure(const std::string& json) {
  const CaseOrViolations c = ParseCaseJson(json);
  EXPECT_FALSE(c.ok()) << json;
  return c.error();
}

TEST(ParseCaseJson, AcceptsAMinimalCase) {
  const CaseOrViolations parsed = ParseCaseJson(R"({"name": "x", "exchanger": {"width": 0.6}})");
  ASSERT_TRUE(parsed.ok()) << FormatViolations(parsed.error());
  EXPECT_TRUE(parsed.error().empty());
  const hxdem::v1::Case& c = *parsed;
  EXPECT_EQ(c.name(), "x");
  EXPECT_TRUE(c.exchanger().has_width());
  EXPECT_DOUBLE_EQ(c.exchanger().width(), 0.6);
  EXPECT_FALSE(c.exchanger().has_height());
}

TEST(ParseCaseJson, UnknownFieldIsNamed) {
  const std::vector<Violation> errors = ParseFailure(R"({"exchanger": {"widht": 0.6}})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "exchanger.widht");
  EXPECT_TRUE(Contains(errors[0].description, "unknown field")) << errors[0].description;
  EXPECT_TRUE(Contains(errors[0].description, "spelling")) << errors[0].description;
}

// Regression: the description said `unknown field ""` where protobuf's
// message did not carry the name; it now names the whole path.
TEST(ParseCaseJson, UnknownFieldDescriptionNamesThePathAndTheClosestField) {
  const std::vector<Violation> errors = ParseFailure(R"({"exchanger": {"widht": 1}})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "exchanger.widht");
  EXPECT_TRUE(Contains(errors[0].description, "unknown field \"exchanger.widht\"")) << errors[0].description;
  EXPECT_TRUE(Contains(errors[0].description, "did you mean \"exchanger.width\"?")) << errors[0].description;
  EXPECT_FALSE(Contains(errors[0].description, "\"\"")) << errors[0].description;
}

TEST(ParseCaseJson, UnknownFieldThatIsNotIdentifierTextKeepsItsPath) {
  const std::vector<Violation> errors =
      ParseFailure(R"({"tubes": [{"x": 0.1}, {"x": 0.2, "dia-meter": 0.06}]})");
  ASSERT_EQ(errors.size(), 1u) << FormatViolations(errors);
  EXPECT_EQ(errors[0].field, "tubes[1].dia-meter");
  EXPECT_TRUE(Contains(errors[0].description, "did you mean \"tubes[1].diameter\"?"))
      << errors[0].description;
}

TEST(ParseCaseJson, EveryUnknownFieldIsListedNotJustTheFirst) {
  const std::vector<Violation> errors =
      ParseFailure(R"({"timescale": 300, "exchanger": {"widht": 1, "heigth": 2}, "bogus": true})");
  ASSERT_EQ(errors.size(), 4u) << FormatViolations(errors);
  // Depth first, keys sorted within an object.
  EXPECT_EQ(errors[0].field, "bogus");
  EXPECT_EQ(errors[1].field, "exchanger.heigth");
  EXPECT_EQ(errors[2].field, "exchanger.widht");
  EXPECT_EQ(errors[3].field, "timescale");
  // Case-insensitive closeness: "timescale" is one case change from timeScale.
  EXPECT_TRUE(Contains(errors[3].description, "did you mean \"timeScale\"?")) << errors[3].description;
  // Nothing close: no guess, but it says where it looked.
  EXPECT_FALSE(Contains(errors[0].description, "did you mean")) << errors[0].description;
  EXPECT_TRUE(Contains(errors[0].description, "a case has no field of that name")) << errors[0].description;
}

TEST(ParseCaseJson, ProtoFieldNamesAreKnownFields) {
  // protobuf accepts proto names (fill_height) as well as JSON names.
  const std::vector<Violation> errors = ParseFailure(R"({"exchanger": {"fill_height": 1.2, "wdth": 1}})");
  ASSERT_EQ(errors.size(), 1u) << FormatViolations(errors);
  EXPECT_EQ(errors[0].field, "exchanger.wdth");
}

TEST(ParseCaseJson, UnknownTopLevelAndNestedFieldsUseJsonNames) {
  const std::vector<Violation> top = ParseFailure(R"({"bogus": 1})");
  const std::vector<Violation> nested = ParseFailure(R"({"materials": {"particleWall": {"frict": 1}}})");
  ASSERT_EQ(top.size(), 1u);
  ASSERT_EQ(nested.size(), 1u);
  EXPECT_EQ(top[0].field, "bogus");
  EXPECT_EQ(nested[0].field, "materials.particleWall.frict");
}

TEST(ParseCaseJson, WrongTypeInAListElementIsNamed) {
  const std::vector<Violation> errors = ParseFailure(R"({"timeScale": 300, "tubes": [{"x": true}]})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "tubes[0].x");
}

TEST(ParseCaseJson, StringForANumberIsNamed) {
  const std::vector<Violation> errors = ParseFailure(R"({"exchanger": {"width": "wide"}})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "exchanger.width") << errors[0].description;
  EXPECT_TRUE(Contains(errors[0].description, "wide")) << errors[0].description;
}

TEST(ParseCaseJson, SyntaxErrorIsReported) {
  const std::vector<Violation> errors = ParseFailure(R"({"exchanger": {"width": }})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_TRUE(Contains(errors[0].description, "not valid JSON")) << errors[0].description;
}

TEST(ParseCaseJson, UnknownEnumValueIsRejected) {
  const std::vector<Violation> errors =
      ParseFailure(R"({"numerics": {"rollingModel": "ROLLING_MODEL_MAGIC"}})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "numerics.rollingModel");
  EXPECT_TRUE(Contains(errors[0].description, "ROLLING_MODEL_MAGIC")) << errors[0].description;
}

TEST(LoadCaseFile, MissingFileNamesThePath) {
  const CaseOrViolations c = LoadCaseFile("/nonexistent/dir/case.json");
  ASSERT_FALSE(c.ok());
  const std::vector<Violation>& errors = c.error();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_TRUE(Contains(errors[0].description, "/nonexistent/dir/case.json"));
}

TEST(CaseToJson, RoundTripsToAnEqualMessage) {
  hxdem::v1::Case c;
  c.set_name("round trip");
  c.mutable_exchanger()->set_width(0.6);
  c.mutable_exchanger()->set_periodic_depth(false);
  c.mutable_tube_grid()->add_column_x(0.3);
  c.mutable_tube_grid()->add_row_z(0.135);
  c.mutable_tube_grid()->set_diameter(0.12);
  c.set_time_scale(300);
  c.mutable_numerics()->set_rolling_model(hxdem::v1::ROLLING_MODEL_EPSD);
  const std::string json = CaseToJson(c);
  EXPECT_TRUE(Contains(json, "\"periodicDepth\": false")) << json;  // explicit false is kept
  EXPECT_TRUE(Contains(json, "\"columnX\"")) << json;
  const CaseOrViolations back = ParseCaseJson(json);
  ASSERT_TRUE(back.ok()) << FormatViolations(back.error());
  EXPECT_EQ(back->SerializeAsString(), c.SerializeAsString());
  EXPECT_EQ(CaseHash(*back), CaseHash(c));
}

TEST(CaseHash, StableAndSensitive) {
  hxdem::v1::Case a;
  a.mutable_exchanger()->set_width(0.6);
  a.set_time_scale(300);
  const std::string h = CaseHash(a);
  EXPECT_EQ(h.size(), 16u);
  EXPECT_EQ(h.find_first_not_of("0123456789abcdef"), std::string::npos) << h;
  EXPECT_EQ(CaseHash(a), h);  // same message, same hash

  hxdem::v1::Case b = a;
  EXPECT_EQ(CaseHash(b), h);
  b.set_time_scale(301);
  EXPECT_NE(CaseHash(b), h);

  // An explicit default differs from an absent field: the hash is of the case as given.
  hxdem::v1::Case c = a;
  c.mutable_exchanger()->set_height(0.81);
  EXPECT_NE(CaseHash(c), h);

  // The empty case hashes to FNV-1a 64 of zero bytes, the offset basis.
  EXPECT_EQ(CaseHash(hxdem::v1::Case()), "cbf29ce484222325");
}

TEST(FormatViolations, OnePerLine) {
  EXPECT_EQ(FormatViolations({{"a.b", "bad"}, {"", "whole case"}}), "a.b: bad\nwhole case");
  EXPECT_EQ(FormatViolations({}), "");
}

TEST(WithDefaults, FillsPaperValuesAndKeepsExplicitOnes) {
  hxdem::v1::Case c;
  c.mutable_exchanger()->set_width(0.6);
  const hxdem::v1::Case d = WithDefaults(c);
  EXPECT_DOUBLE_EQ(d.exchanger().width(), 0.6);
  EXPECT_DOUBLE_EQ(d.exchanger().height(), 0.81);
  EXPECT_DOUBLE_EQ(d.exchanger().fill_height(), 1.81);
  EXPECT_TRUE(d.exchanger().periodic_depth());
  EXPECT_DOUBLE_EQ(d.materials().particle().density(), 1000);
  EXPECT_DOUBLE_EQ(d.materials().wall().shear_modulus(), 7e10);
  EXPECT_DOUBLE_EQ(d.materials().particle_particle().friction(), 0.6);
  EXPECT_DOUBLE_EQ(d.materials().particle_wall().friction(), 0.4);
  EXPECT_DOUBLE_EQ(d.particles().diameter(), 0.04);
  EXPECT_DOUBLE_EQ(d.tracer().thickness(), 0.04);
  EXPECT_DOUBLE_EQ(d.baffle().speed(), 6e-4);
  EXPECT_DOUBLE_EQ(d.time_scale(), 1.0);
  EXPECT_EQ(d.numerics().rolling_model(), hxdem::v1::ROLLING_MODEL_CDT);
  EXPECT_DOUBLE_EQ(d.analysis().boundary_layer_width(), 0.08);
  // Idempotent.
  EXPECT_EQ(WithDefaults(d).SerializeAsString(), d.SerializeAsString());
}

TEST(EstimateParticleCount, PaperBedIsAboutNineteenThousand) {
  // 3.0 x 0.20 x 1.81 m bed less six 0.12 m tubes, x 0.6 / (pi/6 x 0.04^3):
  // (5.43 - 0.0679) x 0.2 x 0.6 / 3.351e-5 = 19,200.
  hxdem::v1::Case c;
  auto* g = c.mutable_tube_grid();
  g->add_column_x(1.005);
  g->add_column_x(1.995);
  for (double z : {0.135, 0.405, 0.675}) g->add_row_z(z);
  g->set_diameter(0.12);
  const int64_t n = EstimateParticleCount(c);
  EXPECT_NEAR(static_cast<double>(n), 19200.0, 100.0);
}

}  // namespace
}  // namespace hxdem::casefile
