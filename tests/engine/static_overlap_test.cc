// A sphere resting on a steel plane under gravity: Hertz static overlap
//   delta = (3 m g / (4 E* sqrt(R)))^{2/3}     (Johnson, Contact Mechanics, 4.22)
// = 3.34 um for the paper's 40 mm semi-coke sphere (E* = 2.85307e8 Pa).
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

TEST(StaticOverlapTest, ReferenceValue) {
  const double m = test::SphereMass(kRadius, test::kCokeDensity);
  EXPECT_NEAR(test::HertzStaticOverlap(m, kG, test::kEStarPW, kRadius), 3.34e-6, 0.005 * 3.34e-6);
}

// Dropped from 0.1 mm above the plane, the e = 0.5 damping brings it to rest
// (the contact's period is ~3 ms); after 0.3 s the overlap is static.
TEST(StaticOverlapTest, SphereDampedToRestOnPlane) {
  SimulationOptions o;
  o.threads = 1;
  Simulation sim(MaterialTable::PaperDefaults(), o);
  sim.walls().push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ(), test::kSteel));
  sim.particles().Add(1, Vec3(0, 0, kRadius + 1e-4), kRadius, test::kCokeDensity, test::kCoke);
  ASSERT_TRUE(sim.Prepare().ok());
  sim.Step(std::llround(0.3 / sim.dt()));
  const ParticleStore& p = sim.particles();
  const double m = p.mass(0);
  const double expected = test::HertzStaticOverlap(m, kG, test::kEStarPW, kRadius);
  RecordProperty("overlap_m", test::Num(kRadius - p.x[0].z()));
  EXPECT_LT(p.v[0].norm(), 1e-6) << "not at rest";
  EXPECT_NEAR(kRadius - p.x[0].z(), expected, 0.01 * expected);
  // The contact carries the weight.
  EXPECT_NEAR(p.f[0].z(), m * kG, 1e-3 * m * kG);
}

// Same with a sphere resting on a sphere resting on the plane: the upper
// contact (R* = R/2, E* particle-particle) carries m g, the lower 2 m g.
TEST(StaticOverlapTest, StackOfTwoSpheres) {
  SimulationOptions o;
  o.threads = 1;
  Simulation sim(MaterialTable::PaperDefaults(), o);
  sim.walls().push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ(), test::kSteel));
  sim.particles().Add(1, Vec3(0, 0, kRadius), kRadius, test::kCokeDensity, test::kCoke);
  sim.particles().Add(2, Vec3(0, 0, 3 * kRadius + 1e-5), kRadius, test::kCokeDensity, test::kCoke);
  ASSERT_TRUE(sim.Prepare().ok());
  sim.Step(std::llround(0.3 / sim.dt()));
  const ParticleStore& p = sim.particles();
  const int64_t lo = test::IndexOf(p, 1), hi = test::IndexOf(p, 2);
  const double m = p.mass(lo);
  const double floor_overlap = test::HertzStaticOverlap(2 * m, kG, test::kEStarPW, kRadius);
  // Sphere-sphere: F = 4/3 E* sqrt(R/2) delta^{3/2} = m g.
  const double pair_overlap = test::HertzStaticOverlap(m, kG, test::kEStarPP, kRadius / 2);
  EXPECT_NEAR(kRadius - p.x[lo].z(), floor_overlap, 0.01 * floor_overlap);
  EXPECT_NEAR(2 * kRadius - (p.x[hi] - p.x[lo]).norm(), pair_overlap, 0.01 * pair_overlap);
}

}  // namespace
}  // namespace hxdem
