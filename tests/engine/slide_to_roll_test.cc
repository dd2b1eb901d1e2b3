// Sliding-to-rolling transition of a sphere launched without spin on a level
// steel plane (mu_s = 0.4, no rolling resistance).
//
// While it slides, kinetic friction mu m g decelerates the centre and spins
// the sphere up: v = v0 - mu g t, w R = (5/2) mu g t. Slip ends when v = w R:
//   t* = 2 v0 / (7 mu g),  v(t*) = 5 v0 / 7
// (e.g. Brilliantov & Poeschel, Kinetic Theory of Granular Gases; any
// mechanics text on the billiard ball).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/engine/engine_test_support.h"
#include "hxdem/simulation.h"
#include "hxdem/walls.h"

namespace hxdem {
namespace {

using test::kG;
using test::kRadius;

constexpr double kMu = 0.4;  // paper particle-wall friction

struct Transition {
  double time = -1;   // [s] first step where the contact point stops slipping
  double speed = 0;   // [m/s] centre speed at that moment
  double final_speed = 0;  // [m/s] a while later (pure rolling, mu_r = 0)
};

Transition Launch(double v0) {
  MaterialTable t = test::PaperMaterials({0.6, 0.0, 0.5}, {kMu, 0.0, 0.5});
  SimulationOptions o;
  o.threads = 1;
  o.dt_fraction = 0.1;
  o.contact.rolling_model = RollingModel::kNone;
  Simulation sim(std::move(t), o);
  const double m = test::SphereMass(kRadius, test::kCokeDensity);
  const double delta = test::HertzStaticOverlap(m, kG, test::kEStarPW, kRadius);
  sim.walls().push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ(), test::kSteel));
  sim.particles().Add(1, Vec3(0, 0, kRadius - delta), kRadius, test::kCokeDensity, test::kCoke);
  sim.particles().v[0] = Vec3(v0, 0, 0);
  Transition out;
  const Status st = sim.Prepare();
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return out;
  const ParticleStore& p = sim.particles();
  const double expected = 2.0 * v0 / (7.0 * kMu * kG);
  const int64_t max_steps = std::llround(3.0 * expected / sim.dt());
  for (int64_t s = 0; s < max_steps; ++s) {
    sim.Step();
    const double slip = p.v[0].x() - p.w[0].y() * kRadius;  // contact-point velocity
    if (slip <= 0.0) {
      out.time = sim.time();
      out.speed = p.v[0].x();
      break;
    }
  }
  sim.Step(std::llround(expected / sim.dt()));
  out.final_speed = p.v[0].x();
  return out;
}

class SlideToRollTest : public ::testing::TestWithParam<double> {};

TEST_P(SlideToRollTest, PureRollingStartsAtTwoV0OverSevenMuG) {
  const double v0 = GetParam();
  const Transition tr = Launch(v0);
  ASSERT_GT(tr.time, 0.0) << "slip never ended";
  RecordProperty("t_star_s", test::Num(tr.time));
  RecordProperty("speed_m_per_s", test::Num(tr.speed));
  const double t_star = 2.0 * v0 / (7.0 * kMu * kG);
  EXPECT_NEAR(tr.time, t_star, 0.02 * t_star);
  EXPECT_NEAR(tr.speed, 5.0 * v0 / 7.0, 0.02 * 5.0 * v0 / 7.0);
  // With mu_r = 0 the rolling sphere keeps its speed.
  EXPECT_NEAR(tr.final_speed, 5.0 * v0 / 7.0, 0.02 * 5.0 * v0 / 7.0);
}

INSTANTIATE_TEST_SUITE_P(LaunchSpeeds, SlideToRollTest, ::testing::Values(0.5, 1.0, 3.0));

}  // namespace
}  // namespace hxdem
