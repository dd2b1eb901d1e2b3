// hxdem-run (server/runner/hxdem_run_main.cc) as a child process: how it
// reports a case it cannot run. A case whose JSON cannot be read stops at the
// parse error; a case that parses has EVERY violation printed, and nothing
// runs. HXDEM_RUN_PATH (a compile definition) names the binary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include "hxdem/case/case_file.h"

#ifndef HXDEM_RUN_PATH
#error "HXDEM_RUN_PATH must name the hxdem-run binary (set by tests/server/CMakeLists.txt)"
#endif

namespace hxdem::server {
namespace {

namespace fs = std::filesystem;

constexpr int kExitUsage = 2;  // hxdem-run: invalid case or usage

// The tiny case with three independent mistakes: a negative width, K < 1 and
// a negative tube diameter.
constexpr const char* kThreeMistakesJson = R"({
  "name": "bad",
  "particles": {"diameter": 0.04},
  "exchanger": {"width": -1, "height": 0.2, "depth": 0.1, "fillHeight": 0.45},
  "tubes": [{"x": 0.15, "z": 0.1, "diameter": -0.06}],
  "timeScale": 0.5
})";

class HxdemRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hxdem_run_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Runs hxdem-run on a case file holding `json`; its exit code, and its
  // stderr in *err. The output directory is dir_/out.
  int RunOn(const std::string& json, std::string* err) {
    const fs::path case_path = dir_ / "case.json";
    std::ofstream(case_path) << json;
    const fs::path err_path = dir_ / "stderr.txt";
    const std::string command = std::string("'") + HXDEM_RUN_PATH + "' '" + case_path.string() + "' --out '" +
                                (dir_ / "out").string() + "' --quiet 2> '" + err_path.string() +
                                "' > /dev/null";
    const int status = std::system(command.c_str());
    std::ifstream in(err_path);
    err->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  fs::path dir_;
};

TEST_F(HxdemRunTest, ParsedCasePrintsEveryViolationAndRunsNothing) {
  const casefile::CaseOrViolations c = casefile::ParseCaseJson(kThreeMistakesJson);
  ASSERT_TRUE(c.ok()) << casefile::FormatViolations(c.error());
  const std::vector<casefile::Violation> expected = casefile::ValidateCase(*c, casefile::Limits{});
  ASSERT_GE(expected.size(), 3u) << casefile::FormatViolations(expected);

  std::string err;
  EXPECT_EQ(RunOn(kThreeMistakesJson, &err), kExitUsage) << err;
  const std::string count = std::to_string(expected.size()) + " problems)";
  EXPECT_NE(err.find(count), std::string::npos) << err;
  for (const casefile::Violation& v : expected) {
    EXPECT_NE(err.find(v.field + ": " + v.description), std::string::npos)
        << "missing \"" << v.field << "\" in:\n"
        << err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "an invalid case must not create its output";
}

// Unparseable JSON stops at the parse error (acceptable: the case could not
// be read), but every unknown field is named with its path.
TEST_F(HxdemRunTest, UnknownFieldsStopAtTheParseErrorNamingEachPath) {
  std::string err;
  EXPECT_EQ(RunOn(R"({"exchanger": {"widht": 0.3}, "timeScale": 0.5, "bogus": 1})", &err), kExitUsage) << err;
  EXPECT_NE(err.find("is not a valid case (2 problems)"), std::string::npos) << err;
  EXPECT_NE(err.find("exchanger.widht"), std::string::npos) << err;
  EXPECT_NE(err.find("did you mean \"exchanger.width\"?"), std::string::npos) << err;
  EXPECT_NE(err.find("bogus"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// --resolved-config prints the resolved study configuration (what external
// tools such as validation/liggghts/ read) and runs nothing.
TEST_F(HxdemRunTest, ResolvedConfigPrintsDerivedGeometryAndRunsNothing) {
  const fs::path out_path = dir_ / "resolved.json";
  const std::string command = std::string("'") + HXDEM_RUN_PATH + "' '" + HXDEM_SOURCE_DIR +
                              "/cases/quick.json' --resolved-config > '" + out_path.string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  std::ifstream in(out_path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  google::protobuf::Struct doc;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(text, &doc).ok()) << text;
  const auto& f = doc.fields();
  EXPECT_EQ(f.at("format").string_value(), "hxdem-resolved-config");
  const auto& geometry = f.at("geometry").struct_value().fields();
  EXPECT_EQ(geometry.at("tubes").list_value().values_size(), 3);  // quick.json: one column, three rows
  EXPECT_DOUBLE_EQ(geometry.at("width").number_value(), 0.6);
  // dt = 0.2 x the Rayleigh time of a 20 mm semi-coke sphere (2.1468e-4 s).
  const auto& numerics = f.at("numerics").struct_value().fields();
  EXPECT_NEAR(numerics.at("dt").number_value(), 0.2 * 2.1468e-4, 1e-8);
  // Default areas derived from the geometry: BL, FAR, MFRL, MFRR and three voidage areas.
  const auto& analysis = f.at("analysis").struct_value().fields();
  EXPECT_EQ(analysis.at("regions").list_value().values_size(), 4);
  EXPECT_GE(analysis.at("voidage_areas").list_value().values_size(), 3);
}

}  // namespace
}  // namespace hxdem::server
