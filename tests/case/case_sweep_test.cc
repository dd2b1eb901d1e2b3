// Sweeps (case_sweep.h): paths resolve to case fields by their JSON names,
// values parse as the field's type, the product has the right size and order,
// and every variant is validated with the variant named in the message.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hxdem/case/case_sweep.h"
#include "tests/case/small_case.h"

namespace hxdem::casefile {
namespace {

TEST(CaseSweepTest, SetsFieldsByTheirJsonNamesAsTheFieldsType) {
  hxdem::v1::Case c = SmallCase();
  EXPECT_TRUE(SetCaseField(&c, "timeScale", "1000").ok());
  EXPECT_EQ(c.time_scale(), 1000.0);
  EXPECT_TRUE(SetCaseField(&c, "tubeGrid.diameter", "0.10").ok());
  EXPECT_EQ(c.tube_grid().diameter(), 0.10);
  EXPECT_TRUE(SetCaseField(&c, "tubeGrid.rowZ[2]", "0.7").ok());
  EXPECT_EQ(c.tube_grid().row_z(2), 0.7);
  EXPECT_TRUE(SetCaseField(&c, "numerics.seed", "7").ok());
  EXPECT_EQ(c.numerics().seed(), 7u);
  EXPECT_TRUE(SetCaseField(&c, "exchanger.periodicDepth", "false").ok());
  EXPECT_FALSE(c.exchanger().periodic_depth());
  EXPECT_TRUE(c.exchanger().has_periodic_depth());
  EXPECT_TRUE(SetCaseField(&c, "numerics.rollingModel", "ROLLING_MODEL_EPSD").ok());
  EXPECT_EQ(c.numerics().rolling_model(), hxdem::v1::ROLLING_MODEL_EPSD);
  EXPECT_TRUE(SetCaseField(&c, "name", "\"wide\"").ok());
  EXPECT_EQ(c.name(), "wide");
  // The proto spelling is accepted too.
  EXPECT_TRUE(SetCaseField(&c, "time_scale", "50").ok());
  EXPECT_EQ(c.time_scale(), 50.0);
}

TEST(CaseSweepTest, ABadPathOrValueSaysWhatIsWrong) {
  hxdem::v1::Case c = SmallCase();
  std::string why = SetCaseField(&c, "tubeGrid.diamter", "0.1").message();
  EXPECT_NE(why.find("tubeGrid has no field 'diamter'"), std::string::npos) << why;
  EXPECT_NE(why.find("diameter"), std::string::npos) << why;  // lists the real ones
  why = SetCaseField(&c, "timeScal", "1").message();
  EXPECT_NE(why.find("the case has no field 'timeScal'"), std::string::npos) << why;
  why = SetCaseField(&c, "timeScale", "fast").message();
  EXPECT_NE(why.find("'fast' is not a value of timeScale, which takes a number"), std::string::npos) << why;
  why = SetCaseField(&c, "numerics.seed", "1.5").message();
  EXPECT_NE(why.find("integer"), std::string::npos) << why;
  why = SetCaseField(&c, "exchanger.periodicDepth", "yes").message();
  EXPECT_NE(why.find("true or false"), std::string::npos) << why;
  why = SetCaseField(&c, "numerics.rollingModel", "EPSD").message();
  EXPECT_NE(why.find("ROLLING_MODEL_EPSD"), std::string::npos) << why;
  why = SetCaseField(&c, "tubeGrid", "1").message();
  EXPECT_NE(why.find("tubeGrid is a group of fields"), std::string::npos) << why;
  why = SetCaseField(&c, "tubeGrid.rowZ", "0.1").message();
  EXPECT_NE(why.find("tubeGrid.rowZ is a list; sweep one element of it, e.g. tubeGrid.rowZ[0]"),
            std::string::npos)
      << why;
  why = SetCaseField(&c, "tubeGrid.rowZ[3]", "0.1").message();
  EXPECT_NE(why.find("has 3 elements"), std::string::npos) << why;
  why = SetCaseField(&c, "timeScale.x", "1").message();
  EXPECT_NE(why.find("timeScale is a single value"), std::string::npos) << why;
  why = SetCaseField(&c, "tubes[x].x", "1").message();
  EXPECT_NE(why.find("NAME[INDEX]"), std::string::npos) << why;
}

TEST(CaseSweepTest, TheProductHasEveryCombinationLastAxisFastest) {
  const std::vector<SweepAxis> axes = {{"timeScale", {"1000", "300", "100"}},
                                       {"tubeGrid.diameter", {"0.10", "0.12"}}};
  const SweepOrViolations sweep = ExpandSweep(SmallCase(), axes);
  ASSERT_TRUE(sweep.ok()) << FormatViolations(sweep.error());
  const std::vector<SweepVariant>& variants = *sweep;
  ASSERT_EQ(variants.size(), 6u);
  const double k[] = {1000, 1000, 300, 300, 100, 100};
  const double d[] = {0.10, 0.12, 0.10, 0.12, 0.10, 0.12};
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(variants[i].c.time_scale(), k[i]) << i;
    EXPECT_EQ(variants[i].c.tube_grid().diameter(), d[i]) << i;
    EXPECT_EQ(variants[i].c.exchanger().width(), 0.6);  // the rest is the base case
    ASSERT_EQ(variants[i].values.size(), 2u);
  }
  EXPECT_EQ(VariantName(axes, variants[3].values), "timeScale=300, tubeGrid.diameter=0.12");
}

TEST(CaseSweepTest, BadAxesAreRejectedWithTheirIndex) {
  SweepOrViolations sweep = ExpandSweep(SmallCase(), {});
  ASSERT_FALSE(sweep.ok());
  ASSERT_EQ(sweep.error().size(), 1u);
  EXPECT_EQ(sweep.error()[0].field, "sweep");

  sweep = ExpandSweep(SmallCase(), {{"timeScale", {"100"}}, {"tubeGrid.diamter", {"0.1", "0.2"}}});
  ASSERT_FALSE(sweep.ok());
  ASSERT_EQ(sweep.error().size(), 1u);  // one message for a wrong path, not one per value
  EXPECT_EQ(sweep.error()[0].field, "sweep[1]");

  sweep = ExpandSweep(SmallCase(), {{"timeScale", {"100", "100", ""}}, {"timeScale", {"5"}}});
  ASSERT_FALSE(sweep.ok());
  const std::string text = FormatViolations(sweep.error());
  EXPECT_NE(text.find("lists the value 100 twice"), std::string::npos) << text;
  EXPECT_NE(text.find("empty value"), std::string::npos) << text;
  EXPECT_NE(text.find("timeScale is swept twice"), std::string::npos) << text;
}

TEST(CaseSweepTest, TheSizeIsBounded) {
  std::vector<std::string> ten, eleven;
  for (int i = 0; i < 10; ++i) ten.push_back(std::to_string(100 + i));
  for (int i = 0; i < 11; ++i) eleven.push_back(std::to_string(1 + i));
  const SweepOrViolations at_limit = ExpandSweep(SmallCase(), {{"timeScale", ten}, {"numerics.seed", ten}});
  ASSERT_TRUE(at_limit.ok()) << FormatViolations(at_limit.error());
  EXPECT_EQ(at_limit->size(), 100u);  // exactly the limit is accepted
  const SweepOrViolations over = ExpandSweep(SmallCase(), {{"timeScale", ten}, {"numerics.seed", eleven}});
  ASSERT_FALSE(over.ok());
  const std::string text = FormatViolations(over.error());
  EXPECT_NE(text.find("the sweep makes 110 variants (10 x 11); at most 100 per sweep"), std::string::npos)
      << text;
}

TEST(CaseSweepTest, EveryVariantIsValidatedAndTheBadOneNamed) {
  // K = 0.5 is below 1: the third variant of four is invalid.
  const SweepOrViolations bad = ValidateSweep(
      SmallCase(), {{"timeScale", {"300", "0.5"}}, {"tubeGrid.diameter", {"0.10", "0.12"}}}, Limits{});
  ASSERT_FALSE(bad.ok());  // nothing handed out when any variant is bad
  const std::vector<Violation>& problems = bad.error();
  ASSERT_FALSE(problems.empty());
  for (const Violation& v : problems) {
    EXPECT_EQ(v.description.find("variant 3 of 4 (timeScale=0.5, tubeGrid.diameter=0.10): ") == 0 ||
                  v.description.find("variant 4 of 4 (timeScale=0.5, tubeGrid.diameter=0.12): ") == 0,
              true)
        << v.field << ": " << v.description;
  }
  EXPECT_EQ(problems[0].field, "timeScale");

  // The server's limits apply to each variant as they do to one case.
  Limits tight;
  tight.max_particles = 100;
  const SweepOrViolations too_big = ValidateSweep(SmallCase(), {{"timeScale", {"300"}}}, tight);
  ASSERT_FALSE(too_big.ok());
  ASSERT_FALSE(too_big.error().empty());
  EXPECT_EQ(too_big.error()[0].description.find("variant 1 of 1 (timeScale=300): "), 0u)
      << too_big.error()[0].description;

  const SweepOrViolations fine = ValidateSweep(SmallCase(), {{"timeScale", {"300", "100"}}}, Limits{});
  ASSERT_TRUE(fine.ok()) << FormatViolations(fine.error());
  EXPECT_EQ(fine->size(), 2u);
}

}  // namespace
}  // namespace hxdem::casefile
