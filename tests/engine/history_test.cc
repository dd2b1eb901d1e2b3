// Contact history survives list events: a tangentially loaded sphere-sphere
// contact gives the same forces whether or not the neighbour list is rebuilt,
// and whether or not a member of the pair is wrapped across a periodic
// boundary. Each event run is compared with an identical run without the
// event; the force histories must agree to 1e-12 relative (a lost or
// mis-oriented tangential spring shows up as an O(1) jump).
//
// Rig: sphere A rests on a steel floor; sphere B sits on A, offset by 1 mm in
// y and rolling without slip over it at 0.2 m/s in +y (w_x = -v/R), so gravity
// loads the A-B contact tangentially while it sticks.
//
// Periodic variant: y is periodic in [4, 7) m. B starts at y = 6.999 and
// crosses y = 7 after ~5 ms; a forced rebuild then wraps it to y ~ 4. All
// y coordinates stay in the binade [4, 8), and the wrap subtracts exactly
// 3 m, so positions and minimum-image distances are computed exactly and the
// comparison with the unwrapped twin can be this tight.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tests/engine/engine_test_support.h"
#include "hxdem/simulation.h"
#include "hxdem/walls.h"

namespace hxdem {
namespace {

using test::kG;
using test::kRadius;

constexpr int64_t kEventStep = 150;  // B has crossed y = 7 by then (~116 steps)
constexpr int64_t kTotalSteps = 300;
constexpr double kSpeed = 0.2;       // [m/s]

struct Rig {
  explicit Rig(bool periodic) : sim(MaterialTable::PaperDefaults(), [&] {
    SimulationOptions o;
    o.threads = 1;
    o.skin = 0.01;  // B moves ~2.6 mm: no automatic rebuild in the window
    if (periodic) {
      o.box.periodic[1] = true;
      o.box.lo = Vec3(0, 4.0, 0);
      o.box.hi = Vec3(0, 7.0, 0);
    }
    return o;
  }()) {
    const double m = test::SphereMass(kRadius, test::kCokeDensity);
    const double floor_overlap = test::HertzStaticOverlap(2 * m, kG, test::kEStarPW, kRadius);
    const double pair_overlap = test::HertzStaticOverlap(m, kG, test::kEStarPP, kRadius / 2);
    const double ya = 6.998, dy = 0.001;
    const double za = kRadius - floor_overlap;
    const double dz = std::sqrt(std::pow(2 * kRadius - pair_overlap, 2) - dy * dy);
    sim.walls().push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ(), test::kSteel));
    sim.particles().Add(1, Vec3(0.5, ya, za), kRadius, test::kCokeDensity, test::kCoke);
    sim.particles().Add(2, Vec3(0.5, ya + dy, za + dz), kRadius, test::kCokeDensity, test::kCoke);
    sim.particles().v[1] = Vec3(0, kSpeed, 0);
    sim.particles().w[1] = Vec3(-kSpeed / kRadius, 0, 0);
  }
  const Vec3& force(int64_t pid) const { return sim.particles().f[test::IndexOf(sim.particles(), pid)]; }
  const Vec3& torque(int64_t pid) const { return sim.particles().t[test::IndexOf(sim.particles(), pid)]; }
  double y(int64_t pid) const { return sim.particles().x[test::IndexOf(sim.particles(), pid)].y(); }
  Vec3 PairSpring() const {
    for (const ContactHistory& h : sim.Contacts()) {
      if (h.a == 1 && h.b == 2) return h.tangential;
    }
    return Vec3::Zero();
  }
  Simulation sim;
};

double RelDiff(const Vec3& a, const Vec3& b) {
  const double scale = std::max(a.norm(), b.norm());
  return scale == 0.0 ? 0.0 : (a - b).norm() / scale;
}

// Steps `event` and `twin` side by side; fires the event before step
// kEventStep + 1 in `event` only; returns the largest relative difference of
// any force or torque after the event.
double CompareAcrossEvent(Rig& event, Rig& twin, double* tangential_fraction) {
  EXPECT_TRUE(event.sim.Prepare().ok());
  EXPECT_TRUE(twin.sim.Prepare().ok());
  event.sim.Step(kEventStep);
  twin.sim.Step(kEventStep);
  // The contact is loaded tangentially: the spring is set and the force on B
  // has a real tangential part (relative to the A-B normal, ~z).
  const Vec3 spring = event.PairSpring();
  EXPECT_GT(spring.norm(), 0.0) << "no tangential history to lose";
  const Vec3 fb = event.force(2);
  *tangential_fraction = std::hypot(fb.x(), fb.y()) / std::abs(fb.z());
  event.sim.RequestRebuild();
  double worst = 0.0;
  for (int64_t s = kEventStep; s < kTotalSteps; ++s) {
    event.sim.Step();
    twin.sim.Step();
    for (int64_t pid : {1, 2}) {
      worst = std::max(worst, RelDiff(event.force(pid), twin.force(pid)));
      worst = std::max(worst, RelDiff(event.torque(pid), twin.torque(pid)));
    }
    worst = std::max(worst, RelDiff(event.PairSpring(), twin.PairSpring()));
  }
  return worst;
}

TEST(HistoryTest, ForcesContinuousAcrossForcedRebuild) {
  Rig event(false), twin(false);
  double tangential = 0;
  const double worst = CompareAcrossEvent(event, twin, &tangential);
  EXPECT_GT(tangential, 1e-3);
  EXPECT_LE(worst, 1e-12);
  EXPECT_GT(event.sim.stats().neighbour_builds, twin.sim.stats().neighbour_builds);
}

TEST(HistoryTest, ForcesContinuousAcrossPeriodicWrap) {
  Rig event(true), twin(true);
  double tangential = 0;
  const double worst = CompareAcrossEvent(event, twin, &tangential);
  EXPECT_GT(tangential, 1e-3);
  EXPECT_LE(worst, 1e-12);
  // The event run wrapped B to the low side; the twin never rebuilt, so B is
  // still past the boundary: the pair straddled it in both.
  EXPECT_LT(event.y(2), 4.1);
  EXPECT_GT(twin.y(2), 7.0);
  EXPECT_GT(event.y(1), 6.9);
}

}  // namespace
}  // namespace hxdem
