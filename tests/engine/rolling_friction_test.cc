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
//
// The tests of a sphere at rest read Simulation::HalfStepSpin, the spin the
// contact law uses, not particles().w (the end-of-step spin, which KE and
// MaxSpeed report and which read zero even when the contacts saw a spin that
// flipped sign every step). The stick threshold of the half-step spin is
// mu_r m g R inv_I dt = 2.6e-3 rad/s here: a held sphere's spin must stay far
// below it, at rounding level.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "tests/engine/engine_test_support.h"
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
  Vec3 w_half() const { return sim.HalfStepSpin(0); }
  // Steps n times; returns the largest |half-step spin| seen.
  double StepMaxHalfSpin(int64_t n) {
    double m = 0.0;
    for (int64_t s = 0; s < n; ++s) {
      sim.Step();
      m = std::max(m, w_half().norm());
    }
    return m;
  }
  Simulation sim;
};

// All three constant-torque variants act with mu_r F_n r_c while the sphere
// rolls (the stick limit and cdt's relative spin only matter near rest, and
// on a wall w_r = w).
class RollingVariantTest : public ::testing::TestWithParam<RollingModel> {};

TEST_P(RollingVariantTest, RollingSphereDeceleratesAtFiveSeventhsMuRG) {
  RollingRig rig(0.0, GetParam());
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

INSTANTIATE_TEST_SUITE_P(ConstantTorqueVariants, RollingVariantTest,
                         ::testing::Values(RollingModel::kConstantTorque,
                                           RollingModel::kConstantTorqueLiteral, RollingModel::kCdt),
                         [](const ::testing::TestParamInfo<RollingModel>& i) {
                           return std::string(i.param == RollingModel::kConstantTorque ? "Stick"
                                              : i.param == RollingModel::kCdt       ? "Cdt"
                                                                                    : "Literal");
                         });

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

// A sphere resting on the level plane whose spin is kicked (as a collision
// would) by w0, below the stick threshold: the stick torque brings the
// half-step spin to zero in one step and it stays zero. (The earlier stick
// limit zeroed the end-of-step spin instead; then the half-step spin read
// -w0, +w0, -w0, ... for ever.)
TEST(ConstantTorqueTest, SphereRestingOnPlaneHalfStepSpinGoesToZeroInOneStep) {
  RollingRig rig(0.0, RollingModel::kConstantTorque);
  ASSERT_TRUE(rig.sim.Prepare().ok());
  rig.sim.Step(2000);  // let the contact settle at rest
  const double w0 = 1e-3;  // [rad/s], 0.4 of the stick threshold
  rig.sim.particles().w[0] += Vec3(0, w0, 0);
  rig.sim.Step();
  RecordProperty("half_step_spin_after_one_step", test::Num(rig.w_half().norm()));
  EXPECT_LT(rig.w_half().norm(), 1e-12) << "half-step spin " << rig.w_half().transpose();
  EXPECT_NEAR(rig.w().y(), 0.5 * w0, 1e-9 * w0) << "end-of-step spin of the stopping step is w0 / 2";
  const double later = rig.StepMaxHalfSpin(1000);
  RecordProperty("max_half_step_spin_next_1000_steps", test::Num(later));
  EXPECT_LT(later, 1e-12);
  EXPECT_LT(rig.v().norm(), 1e-9);
}

// Rolling downhill on a slope with tan(theta) = mu_r / 2 the sphere
// decelerates at (5/7) g (mu_r cos(theta) - sin(theta)) = 0.1751 m/s^2, stops
// after v0^2 / (2 a) = 7.14 mm at t = 0.285 s, and then stays: the friction
// torque R m g sin(theta) is below mu_r m g cos(theta) R, so rolling
// resistance holds it. The half-step spin goes to rounding level, the
// sphere does not creep. (The earlier stick limit left the half-step spin
// flipping with the amplitude it had when it stopped.)
TEST(ConstantTorqueTest, SphereStoppedOnInclineBelowMuRHoldsWithZeroHalfStepSpin) {
  const double tilt = std::atan(0.5 * kMuR);
  RollingRig rig(tilt, RollingModel::kConstantTorque);
  const double v0 = 0.05;
  rig.Roll(v0);
  ASSERT_TRUE(rig.sim.Prepare().ok());
  const double x0 = rig.x().x();
  const double a = 5.0 / 7.0 * kG * (kMuR * std::cos(tilt) - std::sin(tilt));
  EXPECT_NEAR(a, 0.1751, 1e-4);
  rig.RunTo(0.6);  // twice the stopping time
  const double stop = rig.x().x() - x0;
  RecordProperty("stop_distance_m", test::Num(stop));
  EXPECT_NEAR(stop, v0 * v0 / (2.0 * a), 0.02 * v0 * v0 / (2.0 * a));
  const double max_w = rig.StepMaxHalfSpin(std::llround(0.4 / rig.sim.dt()));
  const double creep = rig.x().x() - x0 - stop;
  RecordProperty("max_half_step_spin_rad_per_s", test::Num(max_w));
  RecordProperty("creep_in_0_4_s_m", test::Num(creep));
  EXPECT_LT(max_w, 1e-9) << "the contacts still see a spin; initial spin was 2.5 rad/s";
  EXPECT_LT(std::abs(creep), 1e-9) << "the sphere creeps downhill";
  EXPECT_LT(rig.v().norm(), 1e-9);
}

// The literal EDEM torque (no stick) on the same held sphere: the full torque
// mu_r |F_n| R acts whatever |w|, so the half-step spin cannot settle and
// reverses step after step, and the sphere creeps downhill. The variant is
// kept for comparison studies; this test pins the behaviour the stick limit
// removes.
TEST(ConstantTorqueLiteralTest, SphereOnInclineBelowMuRChattersAndCreeps) {
  const double tilt = std::atan(0.5 * kMuR);
  RollingRig rig(tilt, RollingModel::kConstantTorqueLiteral);
  rig.Roll(0.05);
  ASSERT_TRUE(rig.sim.Prepare().ok());
  rig.RunTo(0.6);
  const double x1 = rig.x().x();
  int flips = 0;
  double prev = rig.w_half().y();
  const int64_t n = 1000;
  for (int64_t s = 0; s < n; ++s) {
    rig.sim.Step();
    const double w = rig.w_half().y();
    flips += (w * prev < 0.0) ? 1 : 0;
    prev = w;
  }
  RecordProperty("spin_reversals_in_1000_steps", flips);
  RecordProperty("creep_m", test::Num(rig.x().x() - x1));
  EXPECT_GT(flips, n / 4);
  EXPECT_GT(rig.x().x() - x1, 0.0);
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

// cdt between two spheres (LIGGGHTS's definition): torque mu_r F_n,el R*
// along the RELATIVE spin w_i - w_j with its normal (torsion) part removed,
// -t on sphere i and +t on sphere j. Two semi-coke spheres overlapping by
// delta along x, no gravity, mu_s = 0 (so the only torque is rolling), and
// approaching at 0.1 m/s so that the damped F_n differs from the elastic one.
struct CdtPair {
  explicit CdtPair(const Vec3& wi, const Vec3& wj)
      : sim(test::PaperMaterials({0.0, kMuR, 0.5}, {0.0, kMuR, 0.5}), [] {
          SimulationOptions o;
          o.gravity = Vec3::Zero();
          o.threads = 1;
          o.contact.rolling_model = RollingModel::kCdt;
          return o;
        }()) {
    sim.particles().Add(1, Vec3(0, 0, 0), kRadius, test::kCokeDensity, test::kCoke);
    sim.particles().Add(2, Vec3(2 * kRadius - kDelta, 0, 0), kRadius, test::kCokeDensity, test::kCoke);
    sim.particles().v[0] = Vec3(0.05, 0, 0);
    sim.particles().v[1] = Vec3(-0.05, 0, 0);
    sim.particles().w[0] = wi;
    sim.particles().w[1] = wj;
  }
  static constexpr double kDelta = 1e-5;  // [m]
  Simulation sim;
};

TEST(CdtTest, PairTorqueFollowsRelativeSpinWithElasticNormalForce) {
  CdtPair pair(Vec3(0, 2.0, 1.0), Vec3(0, -1.0, 1.0));  // relative spin (0, 3, 0): pure rolling
  ASSERT_TRUE(pair.sim.Prepare().ok());
  const ParticleStore& p = pair.sim.particles();
  const double r_eff = kRadius / 2;
  const double fn_el = 4.0 / 3.0 * test::kEStarPP * std::sqrt(r_eff) * std::pow(CdtPair::kDelta, 1.5);
  const double expected = kMuR * fn_el * r_eff;  // 3.01e-4 N m
  RecordProperty("torque_N_m", test::Num(p.t[0].norm()));
  EXPECT_NEAR(p.t[0].y(), -expected, 1e-5 * expected);  // kEStarPP has 6 digits
  EXPECT_NEAR(p.t[1].y(), expected, 1e-5 * expected);
  EXPECT_EQ(p.t[0].x(), 0.0);
  EXPECT_NEAR(p.t[0].z(), 0.0, 1e-12 * expected);
  // The damped normal force is larger (approach): the torque did not use it.
  EXPECT_GT(p.f[0].norm(), 1.05 * fn_el);
}

TEST(CdtTest, EqualSpinsAndTorsionGiveNoTorque) {
  {
    CdtPair pair(Vec3(0, 2.0, 1.0), Vec3(0, 2.0, 1.0));  // co-rotating: no relative spin
    ASSERT_TRUE(pair.sim.Prepare().ok());
    EXPECT_EQ(pair.sim.particles().t[0].norm(), 0.0);
  }
  {
    CdtPair pair(Vec3(3.0, 0, 0), Vec3(0, 0, 0));  // relative spin along the normal: torsion only
    ASSERT_TRUE(pair.sim.Prepare().ok());
    EXPECT_LT(pair.sim.particles().t[0].norm(), 1e-20);
    EXPECT_LT(pair.sim.particles().t[1].norm(), 1e-20);
  }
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
