// The wall contacts as the step evaluates them (engine/src/wall_contacts.cc):
// a sphere at rest on a tube and on a moving plane against the Hertz static
// overlap, and a bed with a tube and a moving floor, bitwise the same on 1 and
// 2 threads.
//
// For a wall contact R* = R of the sphere and m* = m (hxdem/walls.h), so at
// rest the overlap is delta = (3 m g / (4 E* sqrt(R)))^{2/3} (Johnson,
// Contact Mechanics, 4.22): 3.34 um for the paper's 40 mm semi-coke sphere on
// steel, on a tube as on a plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>

#include "hxdem/simulation.h"
#include "hxdem/walls.h"
#include "tests/engine/engine_test_support.h"

namespace hxdem {
namespace {

using test::kG;
using test::kRadius;

constexpr double kTubeRadius = 0.06;  // [m], the paper's 120 mm tubes

// Dropped from 0.1 mm onto the crest of a tube, the e = 0.5 damping brings the
// sphere to rest there (it is exactly above the axis, so nothing pushes it
// sideways); after 0.3 s the overlap is static and the contact carries m g.
TEST(WallContactsTest, SphereDampedToRestOnTube) {
  SimulationOptions o;
  o.threads = 1;
  Simulation sim(MaterialTable::PaperDefaults(), o);
  sim.walls().push_back(Wall::CylinderY("tube", 0.5, 0.2, kTubeRadius, test::kSteel));
  sim.particles().Add(1, Vec3(0.5, 0.0, 0.2 + kTubeRadius + kRadius + 1e-4), kRadius, test::kCokeDensity,
                      test::kCoke);
  ASSERT_TRUE(sim.Prepare().ok());
  sim.Step(std::llround(0.3 / sim.dt()));
  const ParticleStore& p = sim.particles();
  const double m = p.mass(0);
  const double expected = test::HertzStaticOverlap(m, kG, test::kEStarPW, kRadius);
  const double overlap = kTubeRadius + kRadius - std::hypot(p.x[0].x() - 0.5, p.x[0].z() - 0.2);
  RecordProperty("overlap_m", test::Num(overlap));
  EXPECT_LT(p.v[0].norm(), 1e-6) << "not at rest";
  EXPECT_NEAR(overlap, expected, 0.01 * expected);
  EXPECT_NEAR(p.f[0].z(), m * kG, 1e-3 * m * kG);
  EXPECT_EQ(p.x[0].x(), 0.5);  // no sideways push on the crest
}

// A sphere riding a floor that moves down at a constant 10 mm/s (the
// discharge baffle): once the drop's transient has died out it moves with the
// floor, and at zero acceleration the contact again carries exactly m g with
// the static overlap measured from the moving plane.
TEST(WallContactsTest, SphereRidesAMovingFloorAtTheStaticOverlap) {
  SimulationOptions o;
  o.threads = 1;
  Simulation sim(MaterialTable::PaperDefaults(), o);
  sim.walls().push_back(Wall::Plane("baffle", Vec3::Zero(), Vec3::UnitZ(), test::kSteel));
  sim.particles().Add(1, Vec3(0, 0, kRadius + 1e-4), kRadius, test::kCokeDensity, test::kCoke);
  ASSERT_TRUE(sim.Prepare().ok());
  const double speed = 0.01;  // [m/s]
  sim.SetWallVelocity(0, Vec3(0, 0, -speed));
  sim.Step(std::llround(0.3 / sim.dt()));
  const ParticleStore& p = sim.particles();
  const double m = p.mass(0);
  const double expected = test::HertzStaticOverlap(m, kG, test::kEStarPW, kRadius);
  const double floor_z = sim.walls()[0].point.z();
  EXPECT_NEAR(floor_z, -speed * sim.time(), 1e-9);  // the plane moved with its velocity
  EXPECT_NEAR(p.v[0].z(), -speed, 1e-6 * speed);
  EXPECT_NEAR(kRadius - (p.x[0].z() - floor_z), expected, 0.01 * expected);
  EXPECT_NEAR(p.f[0].z(), m * kG, 1e-3 * m * kG);
}

// 1,200 spheres with random velocities and spins over a tube, between side
// walls, on a floor moving down: plane, cylinder and moving-plane contacts
// (and their histories) every step, on 1 and on 2 threads.
std::unique_ptr<Simulation> TubeBed(int threads, RollingModel rolling) {
  constexpr double kWidth = 0.454, kDepth = 0.164;  // [m]: the lattice 2 mm from each side wall
  SimulationOptions o;
  o.threads = threads;
  o.min_particles_per_thread = 1;  // use exactly `threads`
  o.contact.rolling_model = rolling;
  o.box.periodic[1] = true;
  o.box.lo = Vec3(0, 0, 0);
  o.box.hi = Vec3(0, kDepth, 0);
  auto sim = std::make_unique<Simulation>(MaterialTable::PaperDefaults(), o);
  sim->walls().push_back(Wall::Plane("baffle", Vec3::Zero(), Vec3::UnitZ(), test::kSteel));
  sim->walls().push_back(Wall::Plane("left", Vec3::Zero(), Vec3::UnitX(), test::kSteel));
  sim->walls().push_back(Wall::Plane("right", Vec3(kWidth, 0, 0), -Vec3::UnitX(), test::kSteel));
  sim->walls().push_back(Wall::CylinderY("tube", 0.227, 0.15, kTubeRadius, test::kSteel));
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> jitter(-4e-4, 4e-4), speed(-1.0, 1.0);
  const double pitch = 0.041;
  int64_t id = 0;
  for (int k = 0; id < 1200; ++k) {
    for (int j = 0; j < 4 && id < 1200; ++j) {
      for (int i = 0; i < 11 && id < 1200; ++i) {
        const Vec3 x(kRadius + 0.002 + i * pitch + jitter(rng), (j + 0.5) * (kDepth / 4) + jitter(rng),
                     kRadius + 0.002 + k * pitch + jitter(rng));
        if (std::hypot(x.x() - 0.227, x.z() - 0.15) < kTubeRadius + kRadius + 0.001) continue;
        sim->particles().Add(id, x, kRadius, test::kCokeDensity, test::kCoke);
        sim->particles().v.back() = Vec3(speed(rng), speed(rng), speed(rng));
        sim->particles().w.back() = Vec3(speed(rng), speed(rng), speed(rng)) / kRadius;
        ++id;
      }
    }
  }
  return sim;
}

TEST(WallContactsTest, TubeAndMovingFloorTwoThreadsMatchOneThreadBitwise) {
  for (RollingModel model : {RollingModel::kCdt, RollingModel::kConstantTorque, RollingModel::kEpsd}) {
    SCOPED_TRACE("rolling model " + std::to_string(static_cast<int>(model)));
    std::unique_ptr<Simulation> one = TubeBed(1, model), two = TubeBed(2, model);
    ASSERT_TRUE(one->Prepare().ok());
    ASSERT_TRUE(two->Prepare().ok());
    ASSERT_EQ(two->threads(), 2);
    for (Simulation* s : {one.get(), two.get()}) s->SetWallVelocity(0, Vec3(0, 0, -0.05));
    // In chunks, as a study steps: each chunk starts with the first half
    // alone and ends with the gather alone. Every kind of wall is touched:
    // contacts with a stored spring, by wall (keyed -(wall index) - 1).
    int per_wall[4] = {0, 0, 0, 0};
    for (int c = 0; c < 40; ++c) {
      one->Step(10);
      two->Step(10);
      for (const ContactHistory& h : one->Contacts()) {
        if (h.b < 0) ++per_wall[-h.b - 1];
      }
    }
    for (int w = 0; w < 4; ++w) EXPECT_GT(per_wall[w], 0) << "no contact with wall " << w;
    test::ExpectBitwiseEqual(one->particles(), two->particles());
  }
}

}  // namespace
}  // namespace hxdem
