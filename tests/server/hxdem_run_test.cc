// hxdem-run (server/runner/hxdem_run_main.cc) as a child process: how it
// reports a case it cannot run. A case whose JSON cannot be read stops at the
// parse error; a case that parses has EVERY violation printed, and nothing
// runs. HXDEM_RUN_PATH (a compile definition) names the binary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include "hxdem/case/case_file.h"
#include "hxdem/v1/service.pb.h"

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
// `hxdem-run CASE --resolved-config`'s JSON in *doc (written to `out_path`).
void ResolvedConfig(const fs::path& case_path, const fs::path& out_path, google::protobuf::Struct* doc) {
  const std::string command = std::string("'") + HXDEM_RUN_PATH + "' '" + case_path.string() +
                              "' --resolved-config > '" + out_path.string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  std::ifstream in(out_path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(text, doc).ok()) << text;
}

TEST_F(HxdemRunTest, ResolvedConfigPrintsDerivedGeometryAndRunsNothing) {
  google::protobuf::Struct doc;
  ResolvedConfig(fs::path(HXDEM_SOURCE_DIR) / "cases/quick.json", dir_ / "resolved.json", &doc);
  if (HasFatalFailure()) return;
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
  // quick.json cuts no default area; its FAR holds the column's three tubes, left out of the area measured.
  const auto& quick_notes = analysis.at("area_notes").list_value();
  ASSERT_EQ(quick_notes.values_size(), 1);
  EXPECT_EQ(quick_notes.values(0).string_value(),
            "region FAR about the tube column at x = 0.3 m: the rectangle x 0.2 to 0.4 m holds 0.0339292 m^2 of 3 "
            "tubes, left out of the area measured (0.128071 of 0.162 m^2)");
}

// The notes of the voidage areas' cuts reach --resolved-config as the wall
// cut's do (the run log, summary.json, results.h5 and hxdem results take the
// same list, StudyConfigFromCase's): a close-pitched row of two lower tubes
// near the floor, 0.2 m apart (gap 0.08 m < 4 d) with their bottoms at z =
// 0.02 m (1.5 d below reaches z = -0.04 m).
TEST_F(HxdemRunTest, ResolvedConfigSaysWhereTheVoidageAreasAreCut) {
  const fs::path case_path = dir_ / "close.json", out_path = dir_ / "resolved.json";
  std::ofstream(case_path) << R"({
  "name": "close",
  "particles": {"diameter": 0.04},
  "exchanger": {"width": 1.0, "height": 0.5, "depth": 0.12, "fillHeight": 0.8},
  "tubeGrid": {"columnX": [0.4, 0.6], "rowZ": [0.08, 0.3], "diameter": 0.12},
  "timeScale": 1000
})";
  google::protobuf::Struct doc;
  ResolvedConfig(case_path, out_path, &doc);
  if (HasFatalFailure()) return;
  const auto& notes = doc.fields().at("analysis").struct_value().fields().at("area_notes").list_value();
  std::string all;
  for (const auto& n : notes.values()) all += n.string_value() + "\n";
  EXPECT_NE(all.find("voidage area \"beside lower tubes\": the rectangle right of the tube at x = 0.4 m, z = 0.08 m "
                     "is cut at x = 0.5 m, midway to the tube at x = 0.6 m, z = 0.08 m"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("voidage area \"below lower tubes\": the rectangle below the tube at x = 0.6 m, z = 0.08 m is "
                     "cut at the bed's bottom (the baffle at z = 0 m): z 0 to 0.02 m instead of -0.04 to 0.02 m"),
            std::string::npos)
      << all;
}

// The tiny case of the restart test with a seed and a replica count.
std::string TinyCaseJson(int seed, int replicas) {
  return R"({
  "name": "tiny",
  "particles": {"diameter": 0.04},
  "exchanger": {"width": 0.3, "height": 0.2, "depth": 0.1, "periodicDepth": true, "fillHeight": 0.45},
  "tubes": [{"x": 0.15, "z": 0.1, "diameter": 0.06}],
  "timeScale": 1500,
  "numerics": {"seed": ")" +
         std::to_string(seed) + R"(", "replicas": )" + std::to_string(replicas) + "}\n}";
}

// summary.json of a run of `json` in dir/name; a failed run is a test failure.
v1::JobResults RunAndRead(const fs::path& dir, const std::string& name, const std::string& json) {
  const fs::path case_path = dir / (name + ".json");
  std::ofstream(case_path) << json;
  const fs::path out = dir / name;
  const std::string command = std::string("'") + HXDEM_RUN_PATH + "' '" + case_path.string() + "' --out '" +
                              out.string() + "' --quiet > /dev/null 2> '" + (dir / (name + ".err")).string() + "'";
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  std::ifstream in(out / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  v1::JobResults r;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(text, &r).ok()) << text;
  return r;
}

// What is equal between two runs of one seed: everything but wall-clock
// figures and the replica index (equal bytes: bitwise, NaN included).
std::string Comparable(v1::JobResults r) {
  r.mutable_stats()->clear_wall_time();
  r.mutable_stats()->clear_particle_steps_per_second();
  for (v1::TracerResidence& t : *r.mutable_tracers()) t.clear_replica();
  return r.SerializeAsString();
}

// numerics.replicas = 2 with seed 5 runs seeds 5 and 6 as one job: replica 0
// is bitwise the one-run job of seed 5, replica 1 that of seed 6, and the
// pooled counts are theirs together.
TEST_F(HxdemRunTest, TwoReplicasAreTheRunsOfTheirSeedsPooled) {
  const v1::JobResults pooled = RunAndRead(dir_, "pair", TinyCaseJson(5, 2));
  const v1::JobResults five = RunAndRead(dir_, "five", TinyCaseJson(5, 1));
  const v1::JobResults six = RunAndRead(dir_, "six", TinyCaseJson(6, 1));
  ASSERT_EQ(pooled.replica_count(), 2);
  ASSERT_EQ(pooled.replicas_size(), 2);
  EXPECT_EQ(five.replica_count(), 1);
  EXPECT_EQ(five.replicas_size(), 0);
  EXPECT_EQ(pooled.replicas(0).stats().seed(), 5u);
  EXPECT_EQ(pooled.replicas(1).stats().seed(), 6u);
  ASSERT_GT(five.tracers_out(), 0);
  EXPECT_NE(Comparable(five), Comparable(six)) << "another seed, another fill";
  // The case hash is the job's (one case, replicas included) in both.
  v1::JobResults first = pooled.replicas(0), second = pooled.replicas(1);
  first.mutable_stats()->set_case_hash(five.stats().case_hash());
  second.mutable_stats()->set_case_hash(six.stats().case_hash());
  EXPECT_EQ(Comparable(first), Comparable(five));
  EXPECT_EQ(Comparable(second), Comparable(six));

  EXPECT_EQ(pooled.tracers_total(), five.tracers_total() + six.tracers_total());
  EXPECT_EQ(pooled.tracers_out(), five.tracers_out() + six.tracers_out());
  EXPECT_EQ(pooled.tracers_size(), five.tracers_size() + six.tracers_size());
  EXPECT_EQ(pooled.tracers(five.tracers_size()).replica(), 1);
  EXPECT_EQ(pooled.stats().steps(), five.stats().steps() + six.stats().steps());
  ASSERT_EQ(pooled.rt_profile_size(), five.rt_profile_size());
  for (int b = 0; b < pooled.rt_profile_size(); ++b) {
    EXPECT_EQ(pooled.rt_profile(b).count(), five.rt_profile(b).count() + six.rt_profile(b).count()) << b;
    EXPECT_EQ(pooled.rt_profile(b).censored(), five.rt_profile(b).censored() + six.rt_profile(b).censored())
        << b;
  }
  // The tiny bed has no room for MFRL and MFRR (BL and FAR meet), and its
  // FAR holds the tube: the run says so in its log and in summary.json, of
  // the pooled job and one run.
  for (const v1::JobResults* r : {&pooled, &five}) {
    ASSERT_EQ(r->area_notes_size(), 3);
    EXPECT_EQ(r->area_notes(0), "region FAR about the tube column at x = 0.15 m: the rectangle x 0.08 to 0.22 m "
                                "holds 0.00282743 m^2 of 1 tube, left out of the area measured (0.0251726 of "
                                "0.028 m^2)");
    EXPECT_EQ(r->area_notes(1).rfind("region MFRL not made: no room between the left BL (to x = 0.08 m) and "
                                     "the FAR about the tube column at x = 0.15 m (from x = 0.08 m)", 0), 0u)
        << r->area_notes(1);
    EXPECT_EQ(r->area_notes(2).rfind("region MFRR not made: no room between", 0), 0u) << r->area_notes(2);
    for (const auto& g : r->regions()) EXPECT_TRUE(g.name() == "BL" || g.name() == "FAR") << g.name();
  }
  std::ifstream err_in(dir_ / "five.err");
  const std::string err((std::istreambuf_iterator<char>(err_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("hxdem-run: analysis: region MFRL not made: no room"), std::string::npos) << err;
  EXPECT_NE(err.find("hxdem-run: analysis: region MFRR not made: no room"), std::string::npos) << err;

  ASSERT_EQ(pooled.regions_size(), five.regions_size());
  for (int g = 0; g < pooled.regions_size(); ++g) {
    const double a = five.regions(g).vz(), b = six.regions(g).vz();
    EXPECT_DOUBLE_EQ(pooled.regions(g).vz(), 0.5 * (a + b)) << pooled.regions(g).name();
    // Two values: s / sqrt(2) = |a - b| / 2.
    EXPECT_NEAR(pooled.regions(g).vz_std_error(), 0.5 * std::abs(a - b), 1e-12 * std::abs(a) + 1e-18);
  }
}

}  // namespace
}  // namespace hxdem::server
