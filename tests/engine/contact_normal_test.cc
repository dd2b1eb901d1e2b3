// Normal impacts, sphere-sphere and sphere-plane, against Hertz theory and the
// input coefficient of restitution. No gravity, no friction, no rolling
// resistance: the motion is one-dimensional.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "tests/engine/engine_test_support.h"
#include "hxdem/simulation.h"
#include "hxdem/walls.h"

namespace hxdem {
namespace {

using test::kRadius;

enum class Target { kSphere, kPlane };

// What one impact measured.
struct Impact {
  double restitution = 0;   // |v_rel,out| / |v_rel,in|
  double max_overlap = 0;   // [m]
  double peak_force = 0;    // [N]
  double contact_time = 0;  // [s]
  double ke_in = 0, ke_out = 0;  // [J]
};

// Runs one head-on impact at relative speed `speed` [m/s].
// Sphere-sphere: two semi-coke spheres approach along x, each at speed/2.
// Sphere-plane: one sphere falls along -z onto a steel plane at z = 0.
// dt_fraction 0.02 resolves the contact time to better than 1%.
Impact RunImpact(Target target, double e, double speed, RestitutionMode mode,
                 double dt_fraction = 0.02) {
  const PairProperties frictionless{0.0, 0.0, e};
  Simulation sim(test::PaperMaterials(frictionless, frictionless), [&] {
    SimulationOptions o = test::ImpactOptions(dt_fraction);
    o.contact.restitution_mode = mode;
    return o;
  }());
  const double gap = 1e-6;  // [m] start just apart
  if (target == Target::kSphere) {
    sim.particles().Add(1, Vec3(0, 0, 0), kRadius, test::kCokeDensity, test::kCoke);
    sim.particles().Add(2, Vec3(2 * kRadius + gap, 0, 0), kRadius, test::kCokeDensity, test::kCoke);
    sim.particles().v[0] = Vec3(0.5 * speed, 0, 0);
    sim.particles().v[1] = Vec3(-0.5 * speed, 0, 0);
  } else {
    sim.walls().push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ(), test::kSteel));
    sim.particles().Add(1, Vec3(0, 0, kRadius + gap), kRadius, test::kCokeDensity, test::kCoke);
    sim.particles().v[0] = Vec3(0, 0, -speed);
  }
  Impact out;
  const Status st = sim.Prepare();
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return out;
  out.ke_in = sim.KineticEnergy();

  const ParticleStore& p = sim.particles();
  auto overlap = [&] {
    const int64_t a = test::IndexOf(p, 1);
    if (target == Target::kPlane) return kRadius - p.x[a].z();
    const int64_t b = test::IndexOf(p, 2);
    return 2 * kRadius - (p.x[b] - p.x[a]).norm();
  };
  auto relative_speed = [&] {
    const int64_t a = test::IndexOf(p, 1);
    if (target == Target::kPlane) return p.v[a].norm();
    return (p.v[test::IndexOf(p, 2)] - p.v[a]).norm();
  };
  bool touched = false;
  int64_t steps_in_contact = 0;
  // Generous cap: the slowest impact lasts ~450 steps at dt_fraction 0.02.
  for (int s = 0; s < 200000; ++s) {
    sim.Step();
    const double d = overlap();
    if (d > 0) {
      touched = true;
      ++steps_in_contact;
      out.max_overlap = std::max(out.max_overlap, d);
      out.peak_force = std::max(out.peak_force, p.f[test::IndexOf(p, 1)].norm());
    } else if (touched) {
      break;
    }
  }
  EXPECT_TRUE(touched) << "the spheres never met";
  out.contact_time = steps_in_contact * sim.dt();
  out.restitution = relative_speed() / speed;
  out.ke_out = sim.KineticEnergy();
  return out;
}

std::string TargetName(Target t) { return t == Target::kSphere ? "Sphere" : "Plane"; }

// ---------------------------------------------------------------------------
// Restitution, attractive-tail mode: the Hertz-Mindlin damping of eq. (3) with
// beta(e) gives back the input e at any impact speed (Thornton, Cummins &
// Cleary 2013, Powder Technol. 233, sec. 3: the model's e is speed-independent).
class RestitutionTest
    : public ::testing::TestWithParam<std::tuple<Target, double /*e*/, double /*speed*/>> {};

TEST_P(RestitutionTest, EqualsInputWithinOnePercent) {
  const auto [target, e, speed] = GetParam();
  const Impact r = RunImpact(target, e, speed, RestitutionMode::kAttractiveTail);
  RecordProperty("restitution", test::Num(r.restitution));
  EXPECT_NEAR(r.restitution, e, 0.01 * e)
      << TargetName(target) << " e = " << e << " v = " << speed << " m/s";
}

INSTANTIATE_TEST_SUITE_P(
    SpeedsAndRestitutions, RestitutionTest,
    ::testing::Combine(::testing::Values(Target::kSphere, Target::kPlane),
                       ::testing::Values(0.5, 0.9), ::testing::Values(0.01, 0.1, 1.0, 5.0)),
    [](const auto& param_info) {
      // (No structured binding here: its commas would split the macro argument.)
      return TargetName(std::get<0>(param_info.param)) + "_e" +
             std::to_string(std::lround(std::get<1>(param_info.param) * 10)) + "_v" +
             std::to_string(std::lround(std::get<2>(param_info.param) * 100)) + "cm";
    });

// Clipped mode (F_n >= 0): the contact ends when the damped force reaches zero,
// before the spheres separate; for e_in = 0.5 the measured e is 0.5503
// (Thornton et al. 2013, Fig. 4 / Schwager & Poeschel 2008 for the Hertz
// dashpot). Speed-independent, like the attractive-tail value.
class ClippedRestitutionTest
    : public ::testing::TestWithParam<std::tuple<Target, double /*speed*/>> {};

TEST_P(ClippedRestitutionTest, HalfGivesPoint5503) {
  const auto [target, speed] = GetParam();
  const Impact r = RunImpact(target, 0.5, speed, RestitutionMode::kClipped);
  RecordProperty("restitution", test::Num(r.restitution));
  EXPECT_NEAR(r.restitution, 0.5503, 0.01 * 0.5503)
      << TargetName(target) << " v = " << speed << " m/s";
}

INSTANTIATE_TEST_SUITE_P(Speeds, ClippedRestitutionTest,
                         ::testing::Combine(::testing::Values(Target::kSphere, Target::kPlane),
                                            ::testing::Values(0.1, 1.0, 5.0)));

// ---------------------------------------------------------------------------
// Elastic impact at 1 m/s against Hertz theory (Johnson, Contact Mechanics,
// sec. 11.4): delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^{2/5},
// F_max = 4/3 E* sqrt(R*) delta_max^{3/2}, t_c = 2.9432 delta_max / v.
// Reference values for the paper materials (m*, R* = m/2, R/2 for two spheres;
// m, R for the plane):
//   pp: 260.9 um, 80.27 N, 767.9 us;  pw: 227.3 um, 184.3 N, 668.9 us.
struct HertzReference {
  Target target;
  double overlap, force, time;
};

class HertzImpactTest : public ::testing::TestWithParam<HertzReference> {};

TEST_P(HertzImpactTest, OverlapForceAndDurationWithinTwoPercent) {
  const HertzReference ref = GetParam();
  const Impact r = RunImpact(ref.target, 1.0, 1.0, RestitutionMode::kAttractiveTail);
  RecordProperty("max_overlap_m", test::Num(r.max_overlap));
  RecordProperty("peak_force_N", test::Num(r.peak_force));
  RecordProperty("contact_time_s", test::Num(r.contact_time));
  EXPECT_NEAR(r.max_overlap, ref.overlap, 0.02 * ref.overlap);
  EXPECT_NEAR(r.peak_force, ref.force, 0.02 * ref.force);
  EXPECT_NEAR(r.contact_time, ref.time, 0.02 * ref.time);
}

INSTANTIATE_TEST_SUITE_P(PaperMaterials, HertzImpactTest,
                         ::testing::Values(HertzReference{Target::kSphere, 260.9e-6, 80.27, 767.9e-6},
                                           HertzReference{Target::kPlane, 227.3e-6, 184.3, 668.9e-6}),
                         [](const auto& param_info) { return TargetName(param_info.param.target); });

// The closed forms themselves, so a typo in the table above cannot hide.
TEST(HertzImpactTest, ReferenceValuesFollowFromTheClosedForms) {
  const double m = test::SphereMass(kRadius, test::kCokeDensity);
  auto check = [](double e_star, double r_eff, double m_eff, const HertzReference& ref) {
    const double v = 1.0;
    const double d = std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
    EXPECT_NEAR(d, ref.overlap, 1e-3 * ref.overlap);
    EXPECT_NEAR(4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(d, 1.5), ref.force, 1e-3 * ref.force);
    EXPECT_NEAR(2.9432 * d / v, ref.time, 1e-3 * ref.time);
  };
  check(test::kEStarPP, kRadius / 2, m / 2, {Target::kSphere, 260.9e-6, 80.27, 767.9e-6});
  check(test::kEStarPW, kRadius, m, {Target::kPlane, 227.3e-6, 184.3, 668.9e-6});
}

// ---------------------------------------------------------------------------
// Energy: with e = 1 and no friction nothing dissipates; velocity Verlet keeps
// the kinetic energy after the impact within 0.1% of the energy before.
class ElasticEnergyTest : public ::testing::TestWithParam<std::tuple<Target, double /*speed*/>> {};

TEST_P(ElasticEnergyTest, KineticEnergyConservedWithinPointOnePercent) {
  const auto [target, speed] = GetParam();
  const Impact r = RunImpact(target, 1.0, speed, RestitutionMode::kAttractiveTail);
  ASSERT_GT(r.ke_in, 0.0);
  RecordProperty("energy_ratio", test::Num(r.ke_out / r.ke_in));
  EXPECT_NEAR(r.ke_out / r.ke_in, 1.0, 1e-3) << TargetName(target) << " v = " << speed;
}

INSTANTIATE_TEST_SUITE_P(Speeds, ElasticEnergyTest,
                         ::testing::Combine(::testing::Values(Target::kSphere, Target::kPlane),
                                            ::testing::Values(0.01, 0.1, 1.0, 5.0)));

// At the default time step (0.2 Rayleigh time) an elastic impact still keeps
// its energy within 0.1%: the production dt resolves a contact.
TEST(ElasticEnergyTest, DefaultTimeStepKeepsEnergy) {
  const Impact r = RunImpact(Target::kSphere, 1.0, 1.0, RestitutionMode::kAttractiveTail, 0.2);
  EXPECT_NEAR(r.ke_out / r.ke_in, 1.0, 1e-3);
}

}  // namespace
}  // namespace hxdem
