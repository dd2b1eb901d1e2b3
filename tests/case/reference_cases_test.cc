// The shipped case files (cases/*.json) parse, validate clean and say what
// REPRODUCTION.md says.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hxdem/case/case_defaults.h"
#include "hxdem/case/case_file.h"
#include "hxdem/case/tube_layout.h"

namespace hxdem::casefile {
namespace {

hxdem::v1::Case Load(const std::string& name) {
  const std::string path = std::string(HXDEM_SOURCE_DIR) + "/cases/" + name;
  CaseOrViolations c = LoadCaseFile(path);
  EXPECT_TRUE(c.ok()) << FormatViolations(c.error());
  return c.ok() ? std::move(c).value() : hxdem::v1::Case{};
}

TEST(ReferenceCases, PaperParsesAndValidatesClean) {
  const auto c = Load("paper.json");
  const auto vs = ValidateCase(c, Limits{});
  EXPECT_TRUE(vs.empty()) << FormatViolations(vs);

  const auto d = WithDefaults(c);
  EXPECT_DOUBLE_EQ(d.exchanger().width(), 3.0);
  EXPECT_DOUBLE_EQ(d.exchanger().height(), 0.81);
  EXPECT_DOUBLE_EQ(d.exchanger().depth(), 0.20);
  EXPECT_TRUE(d.exchanger().periodic_depth());
  EXPECT_DOUBLE_EQ(d.exchanger().fill_height(), 1.81);
  EXPECT_DOUBLE_EQ(d.baffle().speed(), 6e-4);
  EXPECT_DOUBLE_EQ(d.time_scale(), 100);
  const auto tubes = PlaceTubes(d);
  ASSERT_EQ(tubes.size(), 6u);
  EXPECT_DOUBLE_EQ(tubes[0].x, 1.005);
  EXPECT_DOUBLE_EQ(tubes[1].x, 1.995);
  EXPECT_DOUBLE_EQ(tubes[5].z, 0.675);
  EXPECT_DOUBLE_EQ(tubes[0].radius, 0.06);
  EXPECT_EQ(d.analysis().rt_bin_edges_size(), 10);
  EXPECT_EQ(d.analysis().rt_bin_labels_size(), 9);
  const int64_t n = EstimateParticleCount(c);
  EXPECT_GT(n, 15000);
  EXPECT_LT(n, 25000);
}

TEST(ReferenceCases, QuickParsesAndValidatesClean) {
  const auto c = Load("quick.json");
  const auto vs = ValidateCase(c, Limits{});
  EXPECT_TRUE(vs.empty()) << FormatViolations(vs);
  const int64_t n = EstimateParticleCount(c);
  EXPECT_GT(n, 1000);
  EXPECT_LT(n, 1800);
  EXPECT_EQ(PlaceTubes(WithDefaults(c)).size(), 3u);
}

TEST(ReferenceCases, JsonRoundTripKeepsTheHash) {
  for (const char* name : {"paper.json", "quick.json"}) {
    const auto c = Load(name);
    const CaseOrViolations back = ParseCaseJson(CaseToJson(c));
    ASSERT_TRUE(back.ok()) << FormatViolations(back.error());
    EXPECT_EQ(CaseHash(*back), CaseHash(c)) << name;
  }
  EXPECT_NE(CaseHash(Load("paper.json")), CaseHash(Load("quick.json")));
}

}  // namespace
}  // namespace hxdem::casefile
