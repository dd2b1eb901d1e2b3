// Time-step resolution and the Rayleigh-time guard.
#include <gtest/gtest.h>

#include <string>

#include "tests/engine/engine_test_support.h"
#include "hxdem/simulation.h"

namespace hxdem {
namespace {

// A single paper sphere; t_R = 2.1468e-4 s.
void AddSphere(Simulation& sim) {
  sim.particles().Add(1, Vec3::Zero(), test::kRadius, test::kCokeDensity, test::kCoke);
}

SimulationOptions WithDt(double dt, bool force) {
  SimulationOptions o;
  o.dt = dt;
  o.force_dt = force;
  return o;
}

TEST(DtTest, DefaultIsFifthOfRayleighTime) {
  Simulation sim(MaterialTable::PaperDefaults(), SimulationOptions{});
  AddSphere(sim);
  ASSERT_TRUE(sim.Prepare().ok());
  EXPECT_NEAR(sim.rayleigh_time(), test::kRayleighPaper, 1e-4 * test::kRayleighPaper);
  EXPECT_DOUBLE_EQ(sim.dt(), 0.2 * sim.rayleigh_time());
}

TEST(DtTest, RayleighTimeOfSmallestParticleGoverns) {
  Simulation sim(MaterialTable::PaperDefaults(), SimulationOptions{});
  AddSphere(sim);
  sim.particles().Add(2, Vec3(1, 0, 0), 0.5 * test::kRadius, test::kCokeDensity, test::kCoke);
  ASSERT_TRUE(sim.Prepare().ok());
  EXPECT_NEAR(sim.rayleigh_time(), 0.5 * test::kRayleighPaper, 1e-4 * test::kRayleighPaper);
}

TEST(DtTest, ExplicitDtBelowRayleighTimeIsUsed) {
  Simulation sim(MaterialTable::PaperDefaults(), WithDt(2e-5, false));
  AddSphere(sim);
  ASSERT_TRUE(sim.Prepare().ok());
  EXPECT_DOUBLE_EQ(sim.dt(), 2e-5);
}

TEST(DtTest, ExplicitDtAboveRayleighTimeIsRefused) {
  Simulation sim(MaterialTable::PaperDefaults(), WithDt(1.5 * test::kRayleighPaper, false));
  AddSphere(sim);
  const Status st = sim.Prepare();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(st.message().find("Rayleigh"), std::string::npos) << st.message();
  // The message tells the user how to get past it.
  EXPECT_NE(st.message().find("force_dt"), std::string::npos) << st.message();
}

TEST(DtTest, ExplicitDtAboveRayleighTimeAcceptedWithForceDt) {
  Simulation sim(MaterialTable::PaperDefaults(), WithDt(1.5 * test::kRayleighPaper, true));
  AddSphere(sim);
  const Status st = sim.Prepare();
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_DOUBLE_EQ(sim.dt(), 1.5 * test::kRayleighPaper);
}

TEST(DtTest, DtFractionOutOfRangeIsRefused) {
  SimulationOptions o;
  o.dt_fraction = 1.5;
  Simulation sim(MaterialTable::PaperDefaults(), o);
  AddSphere(sim);
  const Status st = sim.Prepare();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("dt_fraction"), std::string::npos) << st.message();
}

TEST(DtTest, NoParticlesIsAFailedPrecondition) {
  Simulation sim(MaterialTable::PaperDefaults(), SimulationOptions{});
  const Status st = sim.Prepare();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), Status::Code::kFailedPrecondition);
}

}  // namespace
}  // namespace hxdem
