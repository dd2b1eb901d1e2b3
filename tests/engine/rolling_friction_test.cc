// Rolling resistance of a single sphere on a steel plane (paper materials:
// mu_s = 0.4, mu_r = 0.05, e = 0.5).
//
// Constant torque (paper eq. 6): tau = -mu_r F_n R w/|w|. For a sphere rolling
// without slip (I = 2/5 m R^2, friction force F at the contact, a = R alpha):
//   m a = m g sin(theta) - F,   I alpha = R F - mu_r m g cos(theta) R
//   =>  a = (5/7) g (sin(theta) - mu_r cos(theta)).
// On the level plane: deceleration (5/7) mu_r g = 0.3504 m/s^2, so a sphere
// launched at v = 1 m/s stops after v^2 / (2 a) = 1.427 m. A sphere at rest on
// an incline stays at rest iff the friction torque R F = R m g sin(theta) can be
// balanced by mu_r m g cos(theta) R, i.e. iff tan(theta) <= mu_r.
// (Derivation as in Ai et al. 2011, Powder Technol. 206, sec. 2.1, with r_c = R:
// the overlap, ~3 um, changes R by 1e-4.)
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine_test_support.h"
#include "hxdem/simulation.h"
#include "hxdem/walls.h"

namespace hxdem {
namespace {

using test::kG;
using test::kRadius;

constexpr double kMuR = 0.05;

// A semi-coke sphere resting on a steel plane z = 0 at its Hertz static
// overlap, under gravity tilted by `tilt` [rad] about y (downhill is +x).
struct RollingRig {
  explicit RollingRig(double tilt, RollingModel model) : sim(MaterialTable::PaperDefaults(), [&] {
    SimulationOptions o;
    o.gravity = kG * Vec3(std::sin(tilt), 0.0, -std::cos(tilt));
    o.threads = 1;
    o.contact.rolling_model = model;
    return o;
  }()) {
    const double m = test::SphereMass(kRadius, test::kCokeDensity);
    const double delta = test::HertzStaticOverlap(m, kG * std::cos(tilt), test::kEStarPW, kRadius);
    sim.walls().push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ(), test::kSteel));
    sim.particles().Add(1, Vec3(0, 0, kRadius - delta), kRadius, test::kCokeDensity, test::kCoke);
  }
  // Sets a rolling (no-slip) state with speed v [m/s] along +x.
  void Roll(double v) {
    sim.particles().v[0] = Vec3(v, 0, 0);
    sim.particles().w[0] = Vec3(0, v / kRadius, 0);
  }
  // Steps until simulated time t [s].
  void RunTo(double t) {
    const int64_t n = std::llround((t - sim.time()) / sim.dt());
    if (n > 0) sim.Step(n);
  }
  const Vec3& x() const { return sim.particles().x[0]; }
  const Vec3& v() const { return sim.particles().v[0]; }
  const Vec3& w() const { return sim.particles().w[0]; }
  Simulation sim;
};

TEST(ConstantTorqueTest, RollingSphereDeceleratesAtFiveSeventhsMuRG) {
  RollingRig rig(0.0, RollingModel::kConstantTorque);
  rig.Roll(1.0);
  ASSERT_TRUE(rig.sim.Prepare().ok());
  rig.RunTo(0.5);
  const double v1 = rig.v().x(), t1 = rig.sim.time();
  rig.RunTo(2.0);
  const double v2 = rig.v().x(), t2 = rig.sim.time();
  const double decel = (v1 - v2) / (t2 - t1);
  RecordProperty("deceleration_m_per_s2", test::Num(decel));
  const double expected = 5.0 / 7.0 * kMuR * kG;  // 0.3504 m/s^2
  EXPECT_NEAR(expected, 0.3504, 1e-4);
  EXPECT_NEAR(decel, expected, 0.02 * expected);
  // Still rolling without slip: contact-point velocity v - w R stays ~0.
  EXPECT_NEAR(rig.v().x() - rig.w().y() * kRadius, 0.0, 1e-3 * v2);
}

TEST(ConstantTorqueTest, RollingSphereStopsAfterOnePoint427Metres) {
  RollingRig rig(0.0, RollingModel::kConstantTorque);
  rig.Roll(1.0);
  ASSERT_TRUE(rig.sim.Prepare().ok());
  const double x0 = rig.x().x();
  // Expected stop at t = v / a = 2.854 s; allow 4 s.
  const int64_t max_steps = std::llround(4.0 / rig.sim.dt());
  int64_t s = 0;
  while (rig.v().x() > 0.0 && s < max_steps) {
    rig.sim.Step();
    ++s;
  }
  ASSERT_LT(s, max_steps) << "the sphere did not stop within 4 s";
  const double distance = rig.x().x() - x0;
  RecordProperty("stop_distance_m", test::Num(distance));
  EXPECT_NEAR(distance, 1.427, 0.02 * 1.427);
  EXPECT_NEAR(rig.sim.time(), 1.0 / (5.0 / 7.0 * kMuR * kG), 0.02 * 2.854);
}

TEST(ConstantTorqueTest, SphereOnInclineBelowMuRStaysAtRest) {
  const double tilt = std::atan(0.8 * kMuR);
  RollingRig rig(tilt, RollingModel::kConstantTorque);
  ASSERT_TRUE(rig.sim.Prepare().ok());
  const double x0 = rig.x().x();
  rig.RunTo(1.0);
  // Free rolling on a slope with tan = 1.5 mu_r covers ~9 cm in 1 s; here the
  // sphere only chatters about rest: w flips sign step to step, because the
  // full torque mu_r F_n R is applied whatever |w|. The chatter has a small
  // downhill bias: a creep of ~1.25 mu_r g dt = 4e-5 m/s at dt = 0.2 t_R
  // (measured 41 um in 1 s), which vanishes with dt. Bound it at 0.1 mm.
  RecordProperty("creep_m", test::Num(rig.x().x() - x0));
  EXPECT_LT(std::abs(rig.x().x() - x0), 1e-4);
  EXPECT_LT(rig.v().norm(), 1e-3);
}

TEST(ConstantTorqueTest, SphereOnInclineAboveMuRRollsWithAnalyticAcceleration) {
  const double tilt = std::atan(1.5 * kMuR);
  RollingRig rig(tilt, RollingModel::kConstantTorque);
  ASSERT_TRUE(rig.sim.Prepare().ok());
  rig.RunTo(0.25);
  const double v1 = rig.v().x(), t1 = rig.sim.time();
  rig.RunTo(1.0);
  const double v2 = rig.v().x(), t2 = rig.sim.time();
  const double a = (v2 - v1) / (t2 - t1);
  RecordProperty("acceleration_m_per_s2", test::Num(a));
  const double expected = 5.0 / 7.0 * kG * (std::sin(tilt) - kMuR * std::cos(tilt));  // 0.1747
  EXPECT_NEAR(a, expected, 0.05 * expected);
}

// EPSD (Ai et al. 2011 model C): the rolling spring holds a sphere on a slope
// with tan(theta) < mu_r; a sphere started rolling downhill stops and its spin
// decays to zero (the constant torque would chatter instead).
TEST(EpsdTest, SphereOnInclineBelowMuRComesToRest) {
  const double tilt = std::atan(0.5 * kMuR);
  RollingRig rig(tilt, RollingModel::kEpsd);
  rig.Roll(0.05);
  ASSERT_TRUE(rig.sim.Prepare().ok());
  // Full-torque deceleration (5/7) g (mu_r cos - sin) = 0.175 m/s^2 stops it
  // in ~0.3 s; 1.5 s leaves time for the spring's oscillation to damp.
  rig.RunTo(1.5);
  EXPECT_LT(rig.w().norm(), 1e-3) << "initial spin was 2.5 rad/s";
  EXPECT_LT(rig.v().norm(), 1e-3 * kRadius);
  const double x_rest = rig.x().x();
  rig.RunTo(2.0);
  EXPECT_LT(std::abs(rig.x().x() - x_rest), 1e-6) << "the sphere creeps downhill";
}

}  // namespace
}  // namespace hxdem
