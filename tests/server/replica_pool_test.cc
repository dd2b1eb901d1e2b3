// Pooling replicas (server/runner/replica_pool.h) against hand values: two
// made-up replica results whose pooled means, between-replica errors, RT
// counts and summed statistics are worked out below; the finished-replica
// file (checkpoint_file.h) round trip; and the HDF5 layout of a pooled file.
#include <hdf5.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hxdem/analysis.h"
#include "server/runner/checkpoint_file.h"
#include "server/runner/job_outputs.h"
#include "server/runner/replica_pool.h"
#include "server/runner/results_h5.h"

namespace hxdem::server {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TracerResidence Tracer(int64_t id, double x0, double time, double mean_time) {
  return {id, x0, time, time / mean_time};
}

// Replica A: tracers with RT 0.5 and 1.5 in bin L, one still inside in bin
// R (its RT at the stop: 2.0); BL at vx 1, vz -2, solid fraction 0.5.
StudyResult ReplicaA() {
  StudyResult r;
  r.stats.particles = 150;
  r.stats.steps = 100;
  r.stats.settle_steps = 40;
  r.stats.discharge_steps = 60;
  r.stats.dt = 1e-5;
  r.stats.time_scale = 300;
  r.stats.settle_time = 1.0;
  r.stats.discharge_physical_time = 50.0;
  r.stats.wall_seconds = 10.0;
  r.stats.particle_steps_per_second = 1000.0;
  r.stats.threads = 2;
  r.stats.engine_version = "test";
  r.tracers_total = 3;
  r.tracers_out = 2;
  r.mean_residence_time = 20.0;
  r.tracers = {Tracer(1, 0.5, 10.0, 20.0), Tracer(2, 0.5, 30.0, 20.0), Tracer(3, 1.5, kNaN, 20.0)};
  r.rt_profile = RtProfile(r.tracers, {0.0, 1.0, 2.0}, {"L", "R"}, 2.0);
  r.regions = {{"BL", 1.0, -2.0, 0.3, 0.5}};
  r.regions[0].vx_std_error = 0.05;  // the run's batch-means errors, replaced by the pool's
  r.regions[0].samples = 10;
  r.voidages = {{"major_flow", 0.4, 0.01, 10}};
  r.flux = {{0.1, 2.0, 2.0, 0.0}};
  return r;
}

// Replica B: one tracer with RT 1.0 in each bin, none inside; BL at vx 3,
// vz -4, solid fraction 0.7.
StudyResult ReplicaB() {
  StudyResult r = ReplicaA();
  r.stats.steps = 200;
  r.stats.settle_steps = 80;
  r.stats.discharge_steps = 120;
  r.stats.settle_time = 3.0;
  r.stats.discharge_physical_time = 70.0;
  r.stats.wall_seconds = 30.0;
  r.stats.particle_steps_per_second = 2000.0;
  r.tracers_total = 2;
  r.tracers_out = 2;
  r.mean_residence_time = 20.0;
  r.tracers = {Tracer(1, 0.5, 20.0, 20.0), Tracer(2, 1.5, 20.0, 20.0)};
  r.rt_profile = RtProfile(r.tracers, {0.0, 1.0, 2.0}, {"L", "R"}, 3.0);
  r.regions = {{"BL", 3.0, -4.0, 0.3, 0.7}};
  r.regions[0].samples = 20;
  r.voidages = {{"major_flow", 0.6, 0.02, 20}};
  r.flux = {{0.1, 4.0, 2.0, 1.0}};
  return r;
}

TEST(MeanOverReplicasTest, SampleStandardDeviationOverRootN) {
  // 2, 4, 6: mean 4, s = sqrt((4 + 0 + 4) / 2) = 2, error 2 / sqrt(3).
  const MeanAndError e = MeanOverReplicas({2.0, 4.0, 6.0});
  EXPECT_DOUBLE_EQ(e.mean, 4.0);
  EXPECT_DOUBLE_EQ(e.std_error, 2.0 / std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(MeanOverReplicas({5.0}).mean, 5.0);
  EXPECT_TRUE(std::isnan(MeanOverReplicas({5.0}).std_error)) << "one replica has no spread";
  EXPECT_TRUE(std::isnan(MeanOverReplicas({}).mean));
  EXPECT_TRUE(std::isnan(MeanOverReplicas({1.0, kNaN}).mean));
}

TEST(PoolReplicasTest, MeansBetweenReplicaErrorsAndPooledTracers) {
  const PooledResults p = PoolReplicas({ReplicaA(), ReplicaB()});
  EXPECT_EQ(p.replicas, 2);
  const StudyResult& t = p.tables;

  // Regions: mean of (1, 3) is 2 and s = sqrt(2), so the error is 1; the
  // same for vz (-2, -4); solid fraction (0.5, 0.7): 0.6 +- 0.1.
  ASSERT_EQ(t.regions.size(), 1u);
  EXPECT_EQ(t.regions[0].name, "BL");
  EXPECT_DOUBLE_EQ(t.regions[0].vx, 2.0);
  EXPECT_DOUBLE_EQ(t.regions[0].vx_std_error, 1.0);
  EXPECT_DOUBLE_EQ(t.regions[0].vz, -3.0);
  EXPECT_DOUBLE_EQ(t.regions[0].vz_std_error, 1.0);
  EXPECT_NEAR(t.regions[0].solid_fraction, 0.6, 1e-15);
  EXPECT_NEAR(t.regions[0].solid_fraction_std_error, 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(t.regions[0].area, 0.3);
  EXPECT_EQ(t.regions[0].samples, 30);

  // Voidage (0.4, 0.6): 0.5 +- 0.1 between replicas (not the batch errors
  // 0.01, 0.02), samples 10 + 20.
  ASSERT_EQ(t.voidages.size(), 1u);
  EXPECT_NEAR(t.voidages[0].voidage, 0.5, 1e-15);
  EXPECT_NEAR(t.voidages[0].std_error, 0.1, 1e-15);
  EXPECT_EQ(t.voidages[0].samples, 30);

  // Mass balance: the mean of each number.
  ASSERT_EQ(t.flux.size(), 1u);
  EXPECT_DOUBLE_EQ(t.flux[0].z, 0.1);
  EXPECT_DOUBLE_EQ(t.flux[0].measured, 3.0);
  EXPECT_DOUBLE_EQ(t.flux[0].expected, 2.0);
  EXPECT_DOUBLE_EQ(t.flux[0].relative_error, 0.5);

  // Tracers: all five, in replica order, with their replica.
  EXPECT_EQ(t.tracers_total, 5);
  EXPECT_EQ(t.tracers_out, 4);
  EXPECT_DOUBLE_EQ(t.mean_residence_time, 20.0);  // (2 x 20 + 2 x 20) / 4
  ASSERT_EQ(t.tracers.size(), 5u);
  EXPECT_EQ(p.tracer_replica, (std::vector<int32_t>{0, 0, 0, 1, 1}));

  // RT bin L: RT 0.5, 1.5 (A) and 1.0 (B): 3 tracers, mean 1.0, min 0.5,
  // max 1.5, none censored. Bin R: 1.0 (B) left, one of A censored at its
  // stop RT 2.0: count 1, censored 1, mean with it (1.0 + 2.0) / 2 = 1.5.
  ASSERT_EQ(t.rt_profile.size(), 2u);
  const RtBin& l = t.rt_profile[0];
  EXPECT_EQ(l.label, "L");
  EXPECT_EQ(l.count, 3);
  EXPECT_EQ(l.censored, 0);
  EXPECT_DOUBLE_EQ(l.mean, 1.0);
  EXPECT_DOUBLE_EQ(l.min, 0.5);
  EXPECT_DOUBLE_EQ(l.max, 1.5);
  EXPECT_DOUBLE_EQ(l.mean_censored_at_stop, 1.0);
  EXPECT_LE(0.5, l.ci_lo);
  EXPECT_LE(l.ci_lo, l.mean);
  EXPECT_LE(l.mean, l.ci_hi);
  EXPECT_LE(l.ci_hi, 1.5);
  const RtBin& r = t.rt_profile[1];
  EXPECT_EQ(r.label, "R");
  EXPECT_DOUBLE_EQ(r.x0, 1.0);
  EXPECT_DOUBLE_EQ(r.x1, 2.0);
  EXPECT_EQ(r.count, 1);
  EXPECT_EQ(r.censored, 1);
  EXPECT_DOUBLE_EQ(r.mean, 1.0);
  EXPECT_DOUBLE_EQ(r.mean_censored_at_stop, 1.5);
  EXPECT_TRUE(std::isnan(r.ci_lo)) << "one tracer that left: no interval";

  // Statistics: steps and wall time summed, times the mean, the rate over
  // the job: (1000 x 10 + 2000 x 30) / 40.
  EXPECT_EQ(t.stats.steps, 300);
  EXPECT_EQ(t.stats.settle_steps, 120);
  EXPECT_EQ(t.stats.discharge_steps, 180);
  EXPECT_DOUBLE_EQ(t.stats.wall_seconds, 40.0);
  EXPECT_DOUBLE_EQ(t.stats.settle_time, 2.0);
  EXPECT_DOUBLE_EQ(t.stats.discharge_physical_time, 60.0);
  EXPECT_DOUBLE_EQ(t.stats.particle_steps_per_second, 1750.0);
  EXPECT_EQ(t.stats.particles, 150);
  EXPECT_EQ(t.stats.engine_version, "test");
}

// A finished replica's file gives back every double bitwise (NaN too) and is
// refused for another replica.
// A kept replica's result must have the study's areas, name for name: one
// written by a build with other default regions (the tiny bed's MFRL/MFRR,
// dropped at 94b221a) is run again rather than pooled row by row.
TEST(HasTheAreasOfTest, NamesAndOrderOfRegionsAndVoidageAreas) {
  StudyConfig c;
  c.regions = {{"BL", {{0.0, 0.1, 0.0, 1.0}}}};
  c.voidage_areas = {{"major_flow", {{0.2, 0.4, 0.2, 0.6}}}};
  StudyResult r = ReplicaA();
  EXPECT_TRUE(HasTheAreasOf(r, c));
  StudyResult more = r;
  more.regions.push_back({"MFRL", 0.0, -1.0, 0.0, 0.0});  // an older build's extra region
  EXPECT_FALSE(HasTheAreasOf(more, c));
  StudyResult renamed = r;
  renamed.voidages[0].name = "below lower tubes";
  EXPECT_FALSE(HasTheAreasOf(renamed, c));
  StudyConfig fewer = c;
  fewer.regions.clear();
  EXPECT_FALSE(HasTheAreasOf(r, fewer));
}

TEST(ReplicaResultFileTest, RoundTripsBitwiseAndChecksTheStamp) {
  StudyResult r = ReplicaA();
  r.field.nx = 2;
  r.field.nz = 1;
  r.field.vz = {-1e-4, kNaN};
  r.final_state.id = {7};
  r.final_state.position = {Vec3(0.1, 0.2, 0.3)};
  const std::string bytes = EncodeReplicaResult(r, "case replica-result 1");
  Result<StudyResult> back = DecodeReplicaResult(bytes, "case replica-result 1");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(EncodeReplicaResult(back.value(), "case replica-result 1"), bytes);
  EXPECT_EQ(std::bit_cast<uint64_t>(back->tracers[2].time), std::bit_cast<uint64_t>(kNaN));
  EXPECT_EQ(back->rt_profile[1].censored, 1);
  EXPECT_EQ(back->stats.engine_version, "test");
  EXPECT_EQ(back->regions[0].vx_std_error, 0.05);
  EXPECT_EQ(back->regions[0].samples, 10);

  Result<StudyResult> other = DecodeReplicaResult(bytes, "case replica-result 0");
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.status().message().find("another case or replica"), std::string::npos)
      << other.status().message();
  EXPECT_FALSE(DecodeReplicaResult(bytes.substr(0, bytes.size() - 1), "case replica-result 1").ok());
}

class PooledFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hxdem_pooled_file_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::vector<double> ReadDoubles(hid_t file, const std::string& path) {
  const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (ds < 0) return {};
  const hid_t sp = H5Dget_space(ds);
  std::vector<double> out(static_cast<size_t>(H5Sget_simple_extent_npoints(sp)));
  if (!out.empty()) H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Sclose(sp);
  H5Dclose(ds);
  return out;
}

int64_t IntAttr(hid_t file, const std::string& obj, const std::string& name) {
  if (H5Aexists_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT) <= 0) return -1;
  const hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  int64_t v = -1;
  H5Aread(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  return v;
}

// The pooled tables at the usual paths (so a one-run reader reads the
// pooled numbers), the errors beside them, each replica's own tables under
// /replicas/<i>, and the three files of a job.
TEST_F(PooledFileTest, PooledTablesAtTheRootEachReplicaUnderItsGroup) {
  const std::vector<StudyResult> runs = {ReplicaA(), ReplicaB()};
  const PooledResults pooled = PoolReplicas(runs);
  StudyConfig c;
  c.width = 2.0;
  c.height = 1.0;
  c.depth = 0.1;
  c.seed = 7;
  Result<JobOutputs> out = WriteJobOutputs(runs, pooled, c, "{}", "hash", "{}\n", dir_.string());
  ASSERT_TRUE(out.ok()) << out.status().message();
  ASSERT_TRUE(fs::exists(out->xmf_path));
  const hid_t f = H5Fopen(out->h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(IntAttr(f, "/", "replicas"), 2);
  EXPECT_EQ(ReadDoubles(f, "/regions/vx"), (std::vector<double>{2.0}));
  EXPECT_EQ(ReadDoubles(f, "/regions/vx_std_error"), (std::vector<double>{1.0}));
  EXPECT_EQ(ReadDoubles(f, "/replicas/0/regions/vx"), (std::vector<double>{1.0}));
  EXPECT_EQ(ReadDoubles(f, "/replicas/1/regions/vx"), (std::vector<double>{3.0}));
  EXPECT_EQ(ReadDoubles(f, "/observables/residence/time").size(), 5u);
  EXPECT_EQ(ReadDoubles(f, "/replicas/1/observables/residence/time").size(), 2u);
  EXPECT_EQ(IntAttr(f, "/replicas/0/run", "seed"), 7);
  EXPECT_EQ(IntAttr(f, "/replicas/1/run", "seed"), 8);
  EXPECT_EQ(IntAttr(f, "/run", "steps"), 300);
  EXPECT_EQ(IntAttr(f, "/fields", "replica"), 0);
  H5Fclose(f);
}

}  // namespace
}  // namespace hxdem::server
