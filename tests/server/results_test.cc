// Result files: the HDF5 layout read back through the C API, the atomic
// write, the XDMF sidecar and summary.json (written as given; its text, the
// JobResults JSON, and the results table are the client's and tested in
// tests/client/). The study result is built by hand, so no simulation runs.
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/runner/h5_writer.h"
#include "server/runner/job_outputs.h"
#include "server/runner/json_writer.h"
#include "server/runner/results_h5.h"
#include "server/runner/xdmf.h"

namespace hxdem::server {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// 2 snapshots of 5 tracers (tracer 104 has left before the second), a 3 x 2
// field, 2 regions, 2 voidage areas, 1 flux plane, 1 trajectory, 4 final
// particles.
StudyResult MakeResult() {
  StudyResult r;
  r.stats.particles = 4;
  r.stats.steps = 12345;
  r.stats.settle_steps = 2345;
  r.stats.discharge_steps = 10000;
  r.stats.dt = 2.5e-5;
  r.stats.rayleigh_time = 1.25e-4;
  r.stats.time_scale = 300;
  r.stats.settle_time = 0.8;
  r.stats.discharge_physical_time = 1400;
  r.stats.wall_seconds = 42.5;
  r.stats.particle_steps_per_second = 1.5e6;
  r.stats.threads = 2;
  r.stats.engine_version = "0.1.0-test";
  r.tracers_total = 5;
  r.tracers_out = 4;
  r.mean_residence_time = 1300.0;
  for (int i = 0; i < 5; ++i) {
    TracerResidence t;
    t.id = 100 + i;
    t.x0 = 0.1 + 0.2 * i;
    t.time = i == 4 ? kNaN : 1200.0 + 50.0 * i;
    t.rt = i == 4 ? kNaN : t.time / 1300.0;
    r.tracers.push_back(t);
  }
  r.rt_profile.push_back({"No.1", 0.0, 0.5, 3, 0.97, 0.92, 1.01, 0.93, 1.00, 1, 1.2});
  r.rt_profile.push_back({"No.2 \"wall\"", 0.5, 1.0, 1, 1.08, 1.08, 1.08});

  FieldGrid& g = r.field;
  g.nx = 3;
  g.nz = 2;
  g.x0 = 0.0;
  g.z0 = 0.1;
  g.dx = 0.04;
  g.dz = 0.05;
  g.samples = 17;
  for (int c = 0; c < 6; ++c) {
    g.vx.push_back(1e-5 * c);
    g.vz.push_back(-6e-4 - 1e-5 * c);
    g.solid_fraction.push_back(0.5 + 0.01 * c);
    g.slow_cell.push_back(c % 2);
  }
  r.regions.push_back({"MFRC", 1e-6, -6.5e-4, 0.32, 0.57});
  r.regions.push_back({"BL", 0.0, -5.6e-4, 0.13, 0.55});
  r.voidages.push_back({"below_lower_tubes", 0.594, 0.004, 17});
  r.voidages.push_back({"major_flow", 0.436, 0.002, 17});
  r.flux.push_back({0.405, 7.1e-5, 7.2e-5, -0.0139});

  for (int f = 0; f < 2; ++f) {
    PatternSnapshot s;
    s.physical_time = 100.0 * f;
    const int n = f == 0 ? 5 : 4;
    for (int i = 0; i < n; ++i) {
      s.ids.push_back(100 + i);
      s.positions.emplace_back(0.1 + 0.2 * i, 0.05, 0.79 - 0.06 * f);
    }
    r.patterns.push_back(s);
  }
  Trajectory t;
  t.id = 102;
  t.physical_time = {0.0, 10.0, 20.0};
  t.positions = {Vec3(0.5, 0.05, 0.79), Vec3(0.5, 0.05, 0.78), Vec3(0.51, 0.05, 0.77)};
  r.trajectories.push_back(t);

  for (int i = 0; i < 4; ++i) {
    r.final_state.id.push_back(i);
    r.final_state.position.emplace_back(0.1 * i, 0.02, 0.3);
    r.final_state.velocity.emplace_back(0.0, 0.0, -6e-4);
    r.final_state.radius.push_back(0.02);
    r.final_state.tags.push_back(i == 2 ? 1u : 0u);
  }
  return r;
}

StudyConfig MakeConfig() {
  StudyConfig c;
  c.width = 1.0;
  c.height = 0.81;
  c.depth = 0.12;
  c.time_scale = 300;
  return c;
}

class ResultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hxdem_results_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// --- small HDF5 read helpers (test side) -----------------------------------

std::vector<hsize_t> Dims(hid_t file, const std::string& path) {
  const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (ds < 0) return {};
  const hid_t sp = H5Dget_space(ds);
  const int rank = H5Sget_simple_extent_ndims(sp);
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
  H5Sclose(sp);
  H5Dclose(ds);
  return dims;
}

template <typename T>
std::vector<T> Read(hid_t file, const std::string& path, hid_t mem_type) {
  std::vector<hsize_t> dims = Dims(file, path);
  hsize_t n = dims.empty() ? 0 : 1;
  for (hsize_t d : dims) n *= d;
  std::vector<T> out(n);
  const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (ds < 0) return {};
  if (n > 0) H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Dclose(ds);
  return out;
}

std::vector<double> Doubles(hid_t f, const std::string& p) {
  return Read<double>(f, p, H5T_NATIVE_DOUBLE);
}
std::vector<int64_t> Int64s(hid_t f, const std::string& p) {
  return Read<int64_t>(f, p, H5T_NATIVE_INT64);
}

std::vector<std::string> Strings(hid_t file, const std::string& path) {
  const std::vector<hsize_t> dims = Dims(file, path);
  const size_t n = dims.empty() ? 0 : dims[0];
  std::vector<char*> raw(n, nullptr);
  const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (ds < 0) return {};
  const hid_t t = H5Dget_type(ds);
  if (n > 0) H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
  std::vector<std::string> out;
  for (char* s : raw) out.emplace_back(s ? s : "");
  if (n > 0) {
    const hid_t sp = H5Dget_space(ds);
    H5Dvlen_reclaim(t, sp, H5P_DEFAULT, raw.data());
    H5Sclose(sp);
  }
  H5Tclose(t);
  H5Dclose(ds);
  return out;
}

std::string StringAttr(hid_t file, const std::string& obj, const std::string& name) {
  if (H5Aexists_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT) <= 0) return "<missing>";
  const hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  char* s = nullptr;
  H5Aread(a, t, &s);
  std::string out = s ? s : "";
  H5free_memory(s);
  H5Tclose(t);
  H5Aclose(a);
  return out;
}

double DoubleAttr(hid_t file, const std::string& obj, const std::string& name) {
  if (H5Aexists_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT) <= 0) return kNaN;
  const hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  double v = kNaN;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  return v;
}

std::vector<int32_t> IntArrayAttr(hid_t file, const std::string& obj, const std::string& name) {
  if (H5Aexists_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT) <= 0) return {};
  const hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  const hid_t sp = H5Aget_space(a);
  std::vector<int32_t> v(static_cast<size_t>(H5Sget_simple_extent_npoints(sp)));
  H5Aread(a, H5T_NATIVE_INT32, v.data());
  H5Sclose(sp);
  H5Aclose(a);
  return v;
}

bool Exists(hid_t file, const std::string& path) {
  // Walk the path so a missing intermediate group is "false", not an error.
  std::string partial;
  std::stringstream ss(path.substr(1));
  std::string part;
  while (std::getline(ss, part, '/')) {
    partial += "/" + part;
    if (H5Lexists(file, partial.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// --- HDF5 --------------------------------------------------------------------

TEST_F(ResultsTest, WritesH5mdLayoutWithUnitsAndNoTempFile) {
  const std::string h5 = Path("results.h5");
  const Status s = WriteResultsH5(MakeResult(), MakeConfig(), "{\"name\": \"t\"}", "abc123", h5);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(fs::exists(h5));
  EXPECT_FALSE(fs::exists(h5 + ".tmp"));

  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(StringAttr(f, "/", "case_hash"), "abc123");
  EXPECT_EQ(StringAttr(f, "/", "case_json"), "{\"name\": \"t\"}");
  EXPECT_EQ(StringAttr(f, "/", "engine_version"), "0.1.0-test");
  EXPECT_DOUBLE_EQ(DoubleAttr(f, "/", "time_scale"), 300.0);
  EXPECT_EQ(IntArrayAttr(f, "/h5md", "version"), (std::vector<int32_t>{1, 1}));
  EXPECT_EQ(StringAttr(f, "/h5md/author", "name"), "hxdem");
  EXPECT_EQ(StringAttr(f, "/h5md/creator", "version"), "0.1.0-test");

  // Tracer snapshots: [2 frames][5 tracers][3]; tracer 104 NaN in frame 1.
  EXPECT_EQ(Dims(f, "/particles/tracers/position/value"), (std::vector<hsize_t>{2, 5, 3}));
  const std::vector<double> v = Doubles(f, "/particles/tracers/position/value");
  ASSERT_EQ(v.size(), 30u);
  EXPECT_DOUBLE_EQ(v[(0 * 5 + 2) * 3 + 0], 0.5);
  EXPECT_DOUBLE_EQ(v[(1 * 5 + 3) * 3 + 2], 0.73);
  EXPECT_TRUE(std::isnan(v[(1 * 5 + 4) * 3 + 0]));
  EXPECT_FALSE(std::isnan(v[(0 * 5 + 4) * 3 + 0]));
  EXPECT_EQ(Doubles(f, "/particles/tracers/position/time"), (std::vector<double>{0.0, 100.0}));
  EXPECT_EQ(Int64s(f, "/particles/tracers/position/step"), (std::vector<int64_t>{0, 1}));
  EXPECT_EQ(Int64s(f, "/particles/tracers/id"), (std::vector<int64_t>{100, 101, 102, 103, 104}));
  EXPECT_DOUBLE_EQ(DoubleAttr(f, "/particles/tracers", "time_scale"), 300.0);
  EXPECT_EQ(Doubles(f, "/particles/tracers/box/edges"), (std::vector<double>{1.0, 0.12, 0.81}));

  // Final state.
  EXPECT_EQ(Dims(f, "/particles/final/position"), (std::vector<hsize_t>{4, 3}));
  EXPECT_EQ(Dims(f, "/particles/final/velocity"), (std::vector<hsize_t>{4, 3}));
  EXPECT_EQ(Doubles(f, "/particles/final/radius"), std::vector<double>(4, 0.02));
  EXPECT_EQ(Read<uint32_t>(f, "/particles/final/tags", H5T_NATIVE_UINT32),
            (std::vector<uint32_t>{0, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(Doubles(f, "/particles/final/position")[3 * 3 + 0], 0.3);

  // Observables.
  EXPECT_EQ(Int64s(f, "/observables/residence/id").size(), 5u);
  const std::vector<double> times = Doubles(f, "/observables/residence/time");
  ASSERT_EQ(times.size(), 5u);
  EXPECT_DOUBLE_EQ(times[1], 1250.0);
  EXPECT_TRUE(std::isnan(times[4]));
  EXPECT_EQ(Strings(f, "/observables/rt_profile/label"),
            (std::vector<std::string>{"No.1", "No.2 \"wall\""}));
  EXPECT_EQ(Int64s(f, "/observables/rt_profile/count"), (std::vector<int64_t>{3, 1}));
  EXPECT_EQ(Doubles(f, "/observables/rt_profile/min"), (std::vector<double>{0.92, 1.08}));
  EXPECT_EQ(Int64s(f, "/observables/rt_profile/censored"), (std::vector<int64_t>{1, 0}));
  EXPECT_EQ(Doubles(f, "/observables/rt_profile/ci95_low")[0], 0.93);
  EXPECT_EQ(Doubles(f, "/observables/rt_profile/mean_censored_at_stop")[0], 1.2);

  // Fields [nz][nx] = [2][3] with cell-centre coordinates.
  EXPECT_EQ(Dims(f, "/fields/vz"), (std::vector<hsize_t>{2, 3}));
  EXPECT_EQ(Dims(f, "/fields/slow_cell"), (std::vector<hsize_t>{2, 3}));
  EXPECT_DOUBLE_EQ(Doubles(f, "/fields/vz")[1 * 3 + 2], -6e-4 - 5e-5);
  EXPECT_DOUBLE_EQ(Doubles(f, "/fields/solid_fraction")[4], 0.54);
  const std::vector<double> x = Doubles(f, "/fields/x"), z = Doubles(f, "/fields/z");
  ASSERT_EQ(x.size(), 3u);
  ASSERT_EQ(z.size(), 2u);
  EXPECT_NEAR(x[2], 0.10, 1e-12);
  EXPECT_NEAR(z[1], 0.175, 1e-12);
  EXPECT_DOUBLE_EQ(DoubleAttr(f, "/fields", "dx"), 0.04);
  EXPECT_DOUBLE_EQ(DoubleAttr(f, "/fields", "z0"), 0.1);

  // Trajectories, regions, voidage, mass balance, run.
  EXPECT_EQ(Dims(f, "/trajectories/102/position"), (std::vector<hsize_t>{3, 3}));
  EXPECT_EQ(Doubles(f, "/trajectories/102/time"), (std::vector<double>{0.0, 10.0, 20.0}));
  EXPECT_EQ(Strings(f, "/regions/name"), (std::vector<std::string>{"MFRC", "BL"}));
  EXPECT_EQ(Doubles(f, "/regions/vz"), (std::vector<double>{-6.5e-4, -5.6e-4}));
  EXPECT_EQ(Doubles(f, "/voidage/voidage"), (std::vector<double>{0.594, 0.436}));
  EXPECT_EQ(Doubles(f, "/mass_balance/relative_error"), (std::vector<double>{-0.0139}));
  EXPECT_DOUBLE_EQ(DoubleAttr(f, "/run", "wall_seconds"), 42.5);
  EXPECT_DOUBLE_EQ(DoubleAttr(f, "/run", "dt"), 2.5e-5);

  // Every dataset has a unit; spot-check the values.
  const std::vector<std::pair<std::string, std::string>> units = {
      {"/particles/tracers/position/value", "m"}, {"/particles/tracers/position/time", "s"},
      {"/particles/final/velocity", "m/s"},       {"/observables/residence/rt", "1"},
      {"/fields/vx", "m/s"},                      {"/fields/x", "m"},
      {"/regions/area", "m^2"},                   {"/mass_balance/measured", "m^3/s"},
      {"/trajectories/102/time", "s"},            {"/voidage/name", "n/a"}};
  for (const auto& [path, unit] : units) EXPECT_EQ(StringAttr(f, path, "unit"), unit) << path;
  H5Fclose(f);
}

// Walks every dataset in the file and checks that each one has a "unit".
herr_t CheckUnit(hid_t obj, const char* name, const H5O_info_t* info, void* missing) {
  if (info->type == H5O_TYPE_DATASET && H5Aexists_by_name(obj, name, "unit", H5P_DEFAULT) <= 0) {
    static_cast<std::vector<std::string>*>(missing)->push_back(name);
  }
  return 0;
}

// Version 2: every particle at the snapshot times, the flux in each sample
// window and the geometry (tubes, regions, voidage areas) for the figures.
TEST_F(ResultsTest, WritesBedSnapshotsFluxSeriesAndGeometry) {
  StudyResult r = MakeResult();
  for (size_t f = 0; f < r.patterns.size(); ++f) {
    for (int i = 0; i < 4; ++i) {
      r.patterns[f].bed_positions.emplace_back(0.1 * i, 0.02, 0.5 - 0.1 * f);
      r.patterns[f].bed_velocities.emplace_back(0.0, 0.0, -6e-4 * (i + 1));
    }
    r.patterns[f].ids = {1, 3};
  }
  r.flux_series.time = {10.0, 20.0, 30.0};
  r.flux_series.measured = {7.0e-5, 7.1e-5, 7.2e-5};
  r.flux_series.expected = {7.2e-5, 7.2e-5, 7.3e-5};
  StudyConfig c = MakeConfig();
  c.tubes = {{0.3, 0.135, 0.06}, {0.7, 0.405, 0.06}};
  c.regions = {{"BL", {{0.0, 0.08, 0.0, 0.81}, {0.92, 1.0, 0.0, 0.81}}}, {"MFRC", {{0.4, 0.6, 0.0, 0.81}}}};
  c.voidage_areas = {{"major_flow", {{0.1, 0.2, 0.3, 0.4}}}};
  const std::string h5 = Path("results.h5");
  const Status s = WriteResultsH5(r, c, "{}", "h", h5);
  ASSERT_TRUE(s.ok()) << s.message();
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(Dims(f, "/particles/bed/position/value"), (std::vector<hsize_t>{2, 4, 3}));
  EXPECT_DOUBLE_EQ(Doubles(f, "/particles/bed/position/value")[(1 * 4 + 3) * 3 + 2], 0.4);
  EXPECT_EQ(Int64s(f, "/particles/bed/id"), (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(Read<int32_t>(f, "/particles/bed/tracer", H5T_NATIVE_INT32), (std::vector<int32_t>{0, 1, 0, 1}));
  EXPECT_DOUBLE_EQ(Doubles(f, "/particles/bed/velocity/value")[(1 * 4 + 2) * 3 + 2], -1.8e-3);
  EXPECT_EQ(StringAttr(f, "/particles/bed/velocity/value", "unit"), "m/s");
  EXPECT_EQ(Doubles(f, "/particles/bed/position/time"), (std::vector<double>{0.0, 100.0}));
  EXPECT_EQ(Dims(f, "/mass_balance/series/measured"), (std::vector<hsize_t>{3, 1}));
  EXPECT_EQ(Doubles(f, "/mass_balance/series/expected"), (std::vector<double>{7.2e-5, 7.2e-5, 7.3e-5}));
  EXPECT_EQ(Doubles(f, "/geometry/tubes/x"), (std::vector<double>{0.3, 0.7}));
  EXPECT_EQ(Doubles(f, "/geometry/tubes/radius"), (std::vector<double>{0.06, 0.06}));
  EXPECT_DOUBLE_EQ(DoubleAttr(f, "/geometry", "width"), 1.0);
  EXPECT_EQ(Strings(f, "/geometry/regions/name"), (std::vector<std::string>{"BL", "MFRC"}));
  EXPECT_EQ(Int64s(f, "/geometry/regions/owner"), (std::vector<int64_t>{0, 0, 1}));
  EXPECT_EQ(Dims(f, "/geometry/regions/rects"), (std::vector<hsize_t>{3, 4}));
  EXPECT_DOUBLE_EQ(Doubles(f, "/geometry/regions/rects")[1 * 4 + 0], 0.92);
  EXPECT_EQ(Strings(f, "/geometry/voidage_areas/name"), (std::vector<std::string>{"major_flow"}));
  EXPECT_EQ(DoubleAttr(f, "/", "format_version"), 2.0);
  EXPECT_FALSE(Exists(f, "/geometry/area_notes")) << "nothing left out: no notes";
  H5Fclose(f);
}

// The default areas' notes (what a narrow bed left out) are kept beside the
// areas, as RunJob hands them over.
TEST_F(ResultsTest, AreaNotesAreStoredBesideTheAreas) {
  const std::vector<std::string> notes = {"region MFRL not made: no room between the left BL (to x = 0.08 m) and "
                                          "the FAR about the tube column at x = 0.15 m (from x = 0.08 m)",
                                          "region MFRR not made: no room"};
  const std::string h5 = Path("notes.h5");
  const Status s = WriteResultsH5(MakeResult(), MakeConfig(), "{}", "h", h5, notes);
  ASSERT_TRUE(s.ok()) << s.message();
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(Strings(f, "/geometry/area_notes"), notes);
  H5Fclose(f);
}

TEST_F(ResultsTest, FluxSeriesOfTheWrongShapeIsRejected) {
  StudyResult r = MakeResult();
  r.flux_series.time = {10.0, 20.0};
  r.flux_series.measured = {7.0e-5};
  r.flux_series.expected = {7.2e-5, 7.2e-5};
  const std::string h5 = Path("bad.h5");
  const Status s = WriteResultsH5(r, MakeConfig(), "{}", "h", h5);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("flux series has 2 windows, 1 measured"), std::string::npos) << s.message();
  EXPECT_FALSE(fs::exists(h5));
}

TEST_F(ResultsTest, EveryDatasetHasAUnitAttribute) {
  const std::string h5 = Path("results.h5");
  ASSERT_TRUE(WriteResultsH5(MakeResult(), MakeConfig(), "{}", "h", h5).ok());
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  std::vector<std::string> missing;
  ASSERT_GE(H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, CheckUnit, &missing), 0);
  H5Fclose(f);
  EXPECT_TRUE(missing.empty()) << "first dataset without unit: " << missing.front();
}

TEST_F(ResultsTest, EmptyResultStillWritesEveryPath) {
  StudyResult r;
  const std::string h5 = Path("empty.h5");
  const Status s = WriteResultsH5(r, MakeConfig(), "{}", "h", h5);
  ASSERT_TRUE(s.ok()) << s.message();
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* p : {"/particles/tracers/position/value", "/particles/final/position",
                        "/observables/rt_profile/label", "/fields/vx", "/regions/name",
                        "/voidage/voidage", "/mass_balance/z"}) {
    EXPECT_TRUE(Exists(f, p)) << p;
  }
  EXPECT_EQ(Dims(f, "/particles/tracers/position/value"), (std::vector<hsize_t>{0, 0, 3}));
  H5Fclose(f);
}

TEST_F(ResultsTest, MismatchedFieldIsRejectedAndNothingWritten) {
  StudyResult r = MakeResult();
  r.field.vz.pop_back();
  const std::string h5 = Path("bad.h5");
  const Status s = WriteResultsH5(r, MakeConfig(), "{}", "h", h5);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s.message().find("'vz' has 5 cells"), std::string::npos) << s.message();
  EXPECT_FALSE(fs::exists(h5));
  EXPECT_FALSE(fs::exists(h5 + ".tmp"));
}

TEST_F(ResultsTest, UnwritableDirectoryGivesMessageNamingThePath) {
  const std::string h5 = Path("no/such/dir/results.h5");
  const Status s = WriteResultsH5(MakeResult(), MakeConfig(), "{}", "h", h5);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no/such/dir/results.h5.tmp"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("writable"), std::string::npos) << s.message();
}

TEST_F(ResultsTest, RewritingReplacesTheFileAtomically) {
  const std::string h5 = Path("results.h5");
  ASSERT_TRUE(WriteResultsH5(MakeResult(), MakeConfig(), "{}", "first", h5).ok());
  ASSERT_TRUE(WriteResultsH5(MakeResult(), MakeConfig(), "{}", "second", h5).ok());
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(StringAttr(f, "/", "case_hash"), "second");
  H5Fclose(f);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

// --- XDMF --------------------------------------------------------------------

StudyResult WithBed(StudyResult r) {
  for (size_t f = 0; f < r.patterns.size(); ++f) {
    for (int i = 0; i < 4; ++i) {
      r.patterns[f].bed_positions.emplace_back(0.1 * i, 0.02, 0.5);
      r.patterns[f].bed_velocities.emplace_back(0.0, 0.0, -6e-4);
    }
  }
  return r;
}

StudyConfig WithTubes() {
  StudyConfig c = MakeConfig();
  c.tubes = {{0.3, 0.135, 0.06}, {0.7, 0.405, 0.06}};
  return c;
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = 0; (p = text.find(what, p)) != std::string::npos; ++p) ++n;
  return n;
}

TEST_F(ResultsTest, XdmfReferencesTheH5DatasetsByRelativeName) {
  const std::string xmf = Path("results.xmf");
  const Status s = WriteXdmf(WithBed(MakeResult()), WithTubes(), "results.h5", xmf);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_FALSE(fs::exists(xmf + ".tmp"));
  const std::string x = ReadText(xmf);
  EXPECT_EQ(x.rfind("<?xml", 0), 0u);
  EXPECT_NE(x.find("<Xdmf Version=\"3.0\""), std::string::npos);
  EXPECT_EQ(Count(x, "CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(Count(x, "CollectionType=\"Spatial\""), 2u);  // one per snapshot
  EXPECT_EQ(Count(x, "TopologyType=\"Polyvertex\" NumberOfElements=\"4\""), 2u);
  EXPECT_NE(x.find("<Time Value=\"100\"/>"), std::string::npos);
  // The second frame in the XDMF 3 hyperslab form: start 1 0 0, count 1 4 3 of 2 x 4 x 3.
  EXPECT_NE(x.find("results.h5:/particles/bed/position/value|1 0 0:1 1 1:1 4 3:2 4 3<"), std::string::npos);
  EXPECT_NE(x.find("results.h5:/particles/bed/velocity/value|1 0 0:1 1 1:1 4 3:2 4 3<"), std::string::npos);
  EXPECT_EQ(x.find("ItemType=\"HyperSlab\""), std::string::npos);
  for (const char* name : {"\"id\"", "\"tracer\"", "\"radius\"", "\"velocity\" AttributeType=\"Vector\""}) {
    EXPECT_EQ(Count(x, std::string("Attribute Name=") + name), 2u) << name;
  }
  // The exchanger: 2 tubes x 24 facets + 2 side walls, in every frame.
  EXPECT_EQ(Count(x, "TopologyType=\"Quadrilateral\" NumberOfElements=\"50\""), 2u);
  EXPECT_EQ(Count(x, "<Grid "), Count(x, "</Grid>"));
  EXPECT_EQ(Count(x, "<Grid "), 1u + 2u * 3u);
  EXPECT_NE(x.rfind("</Xdmf>"), std::string::npos);
}

TEST_F(ResultsTest, XdmfOfAResultWithoutSnapshotsHasTheExchangerAlone) {
  const std::string x = XdmfDocument(StudyResult{}, WithTubes(), "results.h5");
  EXPECT_EQ(x.find("particles"), std::string::npos);
  EXPECT_EQ(Count(x, "TopologyType=\"Quadrilateral\""), 1u);
  EXPECT_EQ(Count(x, "<Grid "), Count(x, "</Grid>"));
}

TEST_F(ResultsTest, XdmfRejectsAbsoluteH5Name) {
  const Status s = WriteXdmf(MakeResult(), MakeConfig(), "/tmp/results.h5", Path("r.xmf"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("relative"), std::string::npos);
  EXPECT_FALSE(fs::exists(Path("r.xmf")));
}

TEST_F(ResultsTest, XdmfEscapesTheFileName) {
  const std::string x = XdmfDocument(WithBed(MakeResult()), MakeConfig(), "a&b.h5");
  EXPECT_NE(x.find("a&amp;b.h5:/particles/bed/id"), std::string::npos);
  EXPECT_EQ(x.find("a&b.h5"), std::string::npos);
}

// --- JSON --------------------------------------------------------------------

TEST(JsonWriterTest, EscapesAndNestsAndWritesNullForNaN) {
  JsonWriter j(0);
  j.BeginObject()
      .StringField("s", "a\"b\\c\n\x01")
      .NumberField("nan", kNaN)
      .NumberField("x", 0.1)
      .IntField("i", -7)
      .Key("a")
      .BeginArray()
      .Int(1)
      .BeginObject()
      .EndObject()
      .BeginArray()
      .EndArray()
      .EndArray()
      .EndObject();
  EXPECT_EQ(j.Take(),
            "{\"s\":\"a\\\"b\\\\c\\n\\u0001\",\"nan\":null,\"x\":0.1,\"i\":-7,\"a\":[1,{},[]]}");
}

// --- The job's file set ------------------------------------------------------

TEST_F(ResultsTest, WriteJobOutputsLeavesExactlyTheThreeFiles) {
  const std::string out_dir = Path("job/7");  // created on the way
  Result<JobOutputs> out =
      WriteJobOutputs(MakeResult(), MakeConfig(), "{}", "cafe", "{\"tracersTotal\": \"5\"}\n", out_dir);
  ASSERT_TRUE(out.ok()) << out.status().message();
  EXPECT_EQ(out->h5_path, out_dir + "/results.h5");
  EXPECT_EQ(out->xmf_path, out_dir + "/results.xmf");
  EXPECT_EQ(out->summary_json_path, out_dir + "/summary.json");
  EXPECT_EQ(ReadText(out->summary_json_path), out->summary_json);
  EXPECT_EQ(out->summary_json, "{\"tracersTotal\": \"5\"}\n");  // written as given
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out_dir)) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"results.h5", "results.xmf", "summary.json"}));
}

}  // namespace
}  // namespace hxdem::server
