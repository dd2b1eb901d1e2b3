// Oblique impact of a sphere on a flat: Chung & Ooi (2011), "Benchmark tests
// for verifying discrete element modelling codes at particle impact level",
// Granular Matter 13, test 4: an Al2O3 sphere (R = 2.5 mm, E = 380 GPa,
// nu = 0.23, rho = 4000 kg/m^3) hits the flat at |v| = 3.9 m/s with friction
// mu = 0.092 and e_n = 1, at incidence theta from the normal.
//
// Our flat is a plane wall of the same Al2O3 (so E* = E / (2 (1 - nu^2)),
// Chung & Ooi's "same material" variant); in gross sliding the answers below
// do not depend on the stiffness at all.
//
// Rigid-body impulse theory for a contact that slides throughout
// (tan theta > 7/2 mu (1 + e), i.e. theta > 32.8 deg): the friction impulse is
// mu J_n with J_n = m (1 + e) v cos theta, hence
//   tangential restitution  v_t,out / v_t,in = 1 - mu (1 + e) / tan theta
//   spin after the impact   w = 5 mu (1 + e) v cos theta / (2 R).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/engine/engine_test_support.h"
#include "hxdem/simulation.h"
#include "hxdem/walls.h"

namespace hxdem {
namespace {

constexpr double kR = 2.5e-3;        // [m]
constexpr double kE = 380e9;         // [Pa]
constexpr double kNu = 0.23;
constexpr double kRho = 4000.0;      // [kg/m^3]
constexpr double kSpeed = 3.9;       // [m/s]
constexpr double kMu = 0.092;
constexpr double kEn = 1.0;

struct Rebound {
  double tangential_restitution = 0;  // v_x,out / v_x,in of the centre
  double spin = 0;                    // w_y after the impact [rad/s]
  double normal_restitution = 0;
};

Rebound Impact(double theta_deg) {
  MaterialTable t;
  const int alumina = t.Add({"Al2O3", kRho, kE / (2.0 * (1.0 + kNu)), kNu});
  t.SetPair(alumina, alumina, {kMu, 0.0, kEn});
  SimulationOptions o = test::ImpactOptions(0.05);
  Simulation sim(std::move(t), o);
  sim.walls().push_back(Wall::Plane("flat", Vec3::Zero(), Vec3::UnitZ(), alumina));
  sim.particles().Add(1, Vec3(0, 0, kR + 1e-7), kR, kRho, alumina);
  const double th = theta_deg * M_PI / 180.0;
  const Vec3 v_in(kSpeed * std::sin(th), 0, -kSpeed * std::cos(th));
  sim.particles().v[0] = v_in;
  Rebound out;
  const Status st = sim.Prepare();
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return out;
  bool touched = false;
  for (int s = 0; s < 100000; ++s) {
    sim.Step();
    const bool in_contact = sim.particles().x[0].z() < kR;
    touched |= in_contact;
    if (touched && !in_contact) break;
  }
  EXPECT_TRUE(touched);
  const ParticleStore& p = sim.particles();
  out.tangential_restitution = p.v[0].x() / v_in.x();
  out.normal_restitution = -p.v[0].z() / v_in.z();
  out.spin = p.w[0].y();
  return out;
}

struct Case {
  double theta_deg;
  double tangential_restitution;  // reference, from the closed form
  double spin;                    // [rad/s]
};

class ChungOoiTest4 : public ::testing::TestWithParam<Case> {};

TEST_P(ChungOoiTest4, GrossSlidingMatchesImpulseTheory) {
  const Case c = GetParam();
  const Rebound r = Impact(c.theta_deg);
  RecordProperty("tangential_restitution", test::Num(r.tangential_restitution));
  RecordProperty("spin_rad_per_s", test::Num(r.spin));
  EXPECT_NEAR(r.tangential_restitution, c.tangential_restitution, 0.02 * c.tangential_restitution);
  EXPECT_NEAR(r.spin, c.spin, 0.02 * c.spin);
  EXPECT_NEAR(r.normal_restitution, kEn, 0.01);  // elastic normal contact
}

INSTANTIATE_TEST_SUITE_P(Angles, ChungOoiTest4,
                         ::testing::Values(Case{40, 0.781, 550}, Case{60, 0.894, 359},
                                           Case{80, 0.968, 125}),
                         [](const auto& param_info) {
                           return "Theta" + std::to_string(static_cast<int>(param_info.param.theta_deg));
                         });

// The quoted reference numbers are the closed forms evaluated (3 digits).
TEST(ChungOoiTest4, ReferenceValuesFollowFromTheClosedForms) {
  for (const Case& c : {Case{40, 0.781, 550}, Case{60, 0.894, 359}, Case{80, 0.968, 125}}) {
    const double th = c.theta_deg * M_PI / 180.0;
    EXPECT_NEAR(1.0 - kMu * (1.0 + kEn) / std::tan(th), c.tangential_restitution, 1e-3);
    EXPECT_NEAR(5.0 * kMu * (1.0 + kEn) * kSpeed * std::cos(th) / (2.0 * kR), c.spin, 1.0);
  }
}

}  // namespace
}  // namespace hxdem
