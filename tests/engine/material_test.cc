// Material coefficients: the paper's effective moduli, damping ratio and
// Rayleigh time, and the validation messages for bad materials.
#include "hxdem/material.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/engine/engine_test_support.h"

namespace hxdem {
namespace {

using test::kCoke;
using test::kSteel;

constexpr double kRelTol = 1e-5;  // the reference values carry 6 digits

TEST(MaterialTest, PaperDefaultsAreTable1) {
  const MaterialTable t = MaterialTable::PaperDefaults();
  ASSERT_EQ(t.size(), 2);
  EXPECT_DOUBLE_EQ(t.material(kCoke).density, 1000.0);
  EXPECT_DOUBLE_EQ(t.material(kCoke).shear_modulus, 1e8);
  EXPECT_DOUBLE_EQ(t.material(kSteel).density, 7800.0);
  EXPECT_DOUBLE_EQ(t.material(kSteel).shear_modulus, 7e10);
  EXPECT_DOUBLE_EQ(t.pair(kCoke, kCoke).friction, 0.6);
  EXPECT_DOUBLE_EQ(t.pair(kCoke, kSteel).friction, 0.4);
  EXPECT_DOUBLE_EQ(t.pair(kSteel, kCoke).friction, 0.4);  // symmetric
  EXPECT_DOUBLE_EQ(t.pair(kCoke, kCoke).rolling_friction, 0.05);
  EXPECT_DOUBLE_EQ(t.pair(kCoke, kSteel).restitution, 0.5);
  EXPECT_TRUE(t.Validate().ok());
}

// E = 2 G (1 + nu) (isotropic elasticity).
TEST(MaterialTest, YoungsModulusFromShearModulus) {
  const MaterialTable t = MaterialTable::PaperDefaults();
  EXPECT_NEAR(t.material(kCoke).YoungsModulus(), 2.6e8, 1.0);
  EXPECT_NEAR(t.material(kSteel).YoungsModulus(), 1.82e11, 1e3);
}

// 1/E* = sum (1 - nu^2)/E, 1/G* = sum 2 (2 - nu)(1 + nu)/E (EDEM theory
// reference; LIGGGHTS pair_gran hertz/history).
TEST(MaterialTest, EffectiveModuliParticleParticle) {
  const MaterialTable t = MaterialTable::PaperDefaults();
  const PairCoefficients c =
      ComputePairCoefficients(t.material(kCoke), t.material(kCoke), t.pair(kCoke, kCoke));
  EXPECT_NEAR(c.e_star / test::kEStarPP, 1.0, kRelTol);
  EXPECT_NEAR(c.g_star / test::kGStarPP, 1.0, kRelTol);
  EXPECT_DOUBLE_EQ(c.friction, 0.6);
  EXPECT_DOUBLE_EQ(c.rolling, 0.05);
}

TEST(MaterialTest, EffectiveModuliParticleWall) {
  const MaterialTable t = MaterialTable::PaperDefaults();
  const PairCoefficients c =
      ComputePairCoefficients(t.material(kCoke), t.material(kSteel), t.pair(kCoke, kSteel));
  EXPECT_NEAR(c.e_star / test::kEStarPW, 1.0, kRelTol);
  EXPECT_NEAR(c.g_star / test::kGStarPW, 1.0, kRelTol);
  // Order of the two materials does not matter.
  const PairCoefficients r =
      ComputePairCoefficients(t.material(kSteel), t.material(kCoke), t.pair(kSteel, kCoke));
  EXPECT_DOUBLE_EQ(r.e_star, c.e_star);
  EXPECT_DOUBLE_EQ(r.g_star, c.g_star);
}

// beta = ln e / sqrt(ln^2 e + pi^2) (Tsuji et al. 1992 / EDEM): e = 0.5 gives
// -0.215453; e = 1 gives no damping.
TEST(MaterialTest, DampingRatioFromRestitution) {
  const MaterialTable t = MaterialTable::PaperDefaults();
  const Material& coke = t.material(kCoke);
  const PairCoefficients half = ComputePairCoefficients(coke, coke, {0.0, 0.0, 0.5});
  EXPECT_NEAR(half.beta, -0.215453, 1e-6);
  const PairCoefficients elastic = ComputePairCoefficients(coke, coke, {0.0, 0.0, 1.0});
  EXPECT_DOUBLE_EQ(elastic.beta, 0.0);
}

// t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766) (Li, Xu & Thornton 2005).
TEST(MaterialTest, RayleighTimeOfPaperParticle) {
  const MaterialTable t = MaterialTable::PaperDefaults();
  EXPECT_NEAR(RayleighTime(t.material(kCoke), test::kRadius) / test::kRayleighPaper, 1.0, 1e-4);
  // Linear in R.
  EXPECT_NEAR(RayleighTime(t.material(kCoke), 2.0 * test::kRadius) / test::kRayleighPaper, 2.0,
              2e-4);
}

TEST(MaterialTest, ValidateNamesTheBadField) {
  MaterialTable t = MaterialTable::PaperDefaults();
  t.Add({"bad", -1.0, 1e8, 0.3});
  const Status s = t.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s.message().find("density"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("bad"), std::string::npos) << s.message();
}

TEST(MaterialTest, ValidateRejectsRestitutionOutsideUnitInterval) {
  MaterialTable t = MaterialTable::PaperDefaults();
  t.SetPair(kCoke, kCoke, {0.5, 0.05, 1.5});
  const Status s = t.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("restitution"), std::string::npos) << s.message();
}

TEST(MaterialTest, ValidateRejectsPoissonRatioOutOfRange) {
  MaterialTable t;
  t.Add({"rubbery", 1000.0, 1e6, 0.5});
  const Status s = t.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("Poisson"), std::string::npos) << s.message();
}

TEST(MaterialTest, ValidateRejectsEmptyTable) {
  const MaterialTable t;
  const Status s = t.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("materials"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace hxdem
