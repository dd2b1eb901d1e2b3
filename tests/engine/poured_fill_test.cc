// The poured fill (StudyConfig::fill_mode = FillMode::kPoured): the bed
// poured from above in batches holds exactly FillCount particles, settles
// without overlaps beyond the Hertz overlap of its own weight, packs like a
// poured random bed of spheres, and is a function of the seed alone (the
// thread count changes nothing).
//
// The bed: 0.4 m wide, 0.16 m periodic depth, one 60 mm tube at z = 0.1 m,
// filled to 0.45 m with 40 mm spheres (about 500), the constant-torque rolling
// model (it settles in about a second; the cdt default is slow to settle on
// beds this small, docs/validation.md). The discharge is stopped after its
// first 10 steps: the final state is the settled bed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "hxdem/common/bed_formulas.h"
#include "hxdem/study.h"
#include "hxdem/study_checkpoint.h"

namespace hxdem {
namespace {

constexpr double kD = 0.04;  // particle diameter [m]

StudyConfig PouredBed() {
  StudyConfig c;
  c.sizes = {SizeClass{kD, 1.0}};
  c.width = 0.4;
  c.depth = 0.16;
  c.height = 0.2;
  c.fill_height = 0.45;
  c.tubes = {{0.2, 0.1, 0.03}};
  c.fill_mode = FillMode::kPoured;
  c.time_scale = 1000.0;
  c.tracer_z0 = 0.0;
  c.tracer_z1 = 0.2;
  c.tracked_particles = 0;
  c.threads = 1;
  c.seed = 5;
  c.field_dx = c.field_dz = 0.05;
  c.max_physical_time = 1e-9;  // one chunk of discharge: the final state is the settled bed
  c.contact.rolling_model = RollingModel::kConstantTorque;
  return c;
}

// Periodic minimum image along y.
Vec3 Separation(const StudyConfig& c, const Vec3& a, const Vec3& b) {
  Vec3 d = a - b;
  d[1] -= c.depth * std::round(d[1] / c.depth);
  return d;
}

// Solid fraction of the box [x0, x1] x (whole depth) x [z0, z1], by the
// share of a regular grid of points (2 mm apart, a tenth of a radius) that
// lies inside a sphere.
double BoxSolidFraction(const StudyConfig& c, const FinalParticles& f, double x0, double x1, double z0,
                        double z1) {
  constexpr double h = 0.002;
  const int columns = static_cast<int>(std::ceil(c.width / kD));
  int64_t inside = 0, total = 0;
  std::vector<std::vector<size_t>> near(columns);  // spheres cut by the plane z, by the column of x
  for (double z = z0 + 0.5 * h; z < z1; z += h) {
    for (auto& col : near) col.clear();
    for (size_t i = 0; i < f.position.size(); ++i) {
      if (std::abs(f.position[i][2] - z) >= f.radius[i]) continue;
      for (int k = 0; k < columns; ++k) {
        if (std::abs(f.position[i][0] - (k + 0.5) * kD) < f.radius[i] + 0.5 * kD) near[k].push_back(i);
      }
    }
    for (double x = x0 + 0.5 * h; x < x1; x += h) {
      const std::vector<size_t>& col = near[std::clamp(static_cast<int>(x / kD), 0, columns - 1)];
      for (double y = 0.5 * h; y < c.depth; y += h) {
        ++total;
        const Vec3 p(x, y, z);
        for (size_t i : col) {
          if (Separation(c, p, f.position[i]).squaredNorm() < f.radius[i] * f.radius[i]) {
            ++inside;
            break;
          }
        }
      }
    }
  }
  return total > 0 ? double(inside) / double(total) : 0.0;
}

class PouredFillTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Result<StudyResult> r = RunStudy(PouredBed(), nullptr, nullptr);
    ASSERT_TRUE(r.ok()) << r.status().message();
    result_ = new StudyResult(std::move(r).value());
  }
  static void TearDownTestSuite() { delete result_; }
  static const StudyResult& R() { return *result_; }
  static StudyResult* result_;
};
StudyResult* PouredFillTest::result_ = nullptr;

TEST_F(PouredFillTest, HoldsExactlyTheFillCount) {
  const StudyConfig c = PouredBed();
  EXPECT_EQ(R().stats.particles, FillCount(c));
  EXPECT_EQ(static_cast<int64_t>(R().final_state.id.size()), FillCount(c));
  EXPECT_GT(FillCount(c), 400);
  // More than one batch: a batch fills a quarter of a 4 d layer.
  EXPECT_GT(FillCount(c), 3 * bed::PourBatchSize(c.width * c.depth, kD, std::pow(kD, 3) * M_PI / 6));
}

TEST_F(PouredFillTest, SettledWithoutOverlapsBeyondTheWeightsHertzOverlap) {
  // The largest Hertz overlap the bed's weight can make: the whole bed
  // (mass M) on one contact, delta = (9 F^2 / (16 R* E*^2))^(1/3), R* = d/4,
  // E* = E / (2 (1 - nu^2)), E = 2 G (1 + nu). Any overlap beyond it would be
  // a fill that created spheres inside each other.
  const StudyConfig c = PouredBed();
  const FinalParticles& f = R().final_state;
  const Material& m = c.materials.material(c.particle_material);
  const double mass = m.density * M_PI / 6 * kD * kD * kD * double(f.id.size());
  const double e = 2 * m.shear_modulus * (1 + m.poisson), e_star = e / (2 * (1 - m.poisson * m.poisson));
  const double force = mass * 9.81;
  const double bound = std::cbrt(9 * force * force / (16 * (kD / 4) * e_star * e_star));
  ASSERT_LT(bound, 0.05 * kD) << "the bound itself is a small overlap";
  double worst = 0.0;
  for (size_t i = 0; i < f.position.size(); ++i) {
    for (size_t j = i + 1; j < f.position.size(); ++j) {
      worst = std::max(worst, f.radius[i] + f.radius[j] - Separation(c, f.position[i], f.position[j]).norm());
    }
    const TubeSpec& t = c.tubes[0];
    worst =
        std::max(worst, t.radius + f.radius[i] - std::hypot(f.position[i][0] - t.x, f.position[i][2] - t.z));
    worst = std::max(worst, f.radius[i] - f.position[i][0]);
    worst = std::max(worst, f.position[i][0] + f.radius[i] - c.width);
    worst = std::max(worst, c.baffle_z0 + f.radius[i] - f.position[i][2]);
  }
  EXPECT_LT(worst, bound) << "largest overlap " << worst << " m";
  std::printf("largest overlap after settling: %.3g m (%.3g d); bound %.3g m\n", worst, worst / kD, bound);
}

TEST_F(PouredFillTest, PacksLikeAPouredRandomBed) {
  // Away from the side walls, the tube and the surface (2 d from each), the
  // solid fraction of a poured bed of equal spheres lies between random loose
  // packing, 0.555 (Onoda & Liniger, Phys. Rev. Lett. 64, 2727 (1990)), and
  // random close packing, 0.637 (Scott & Kilgour, J. Phys. D 2, 863 (1969));
  // a lattice would not settle into that range.
  const StudyConfig c = PouredBed();
  const FinalParticles& f = R().final_state;
  double top = 0.0;
  for (size_t i = 0; i < f.position.size(); ++i) top = std::max(top, f.position[i][2] + f.radius[i]);
  const double z0 = c.tubes[0].z + c.tubes[0].radius + 2 * kD, z1 = top - 2 * kD;
  ASSERT_GT(z1 - z0, 3 * kD) << "the bed top at " << top << " m leaves no interior";
  const double phi = BoxSolidFraction(c, f, 2 * kD, c.width - 2 * kD, z0, z1);
  std::printf("solid fraction of the interior (z %.3f to %.3f m): %.4f; bed top %.3f m\n", z0, z1, phi, top);
  EXPECT_GT(phi, 0.555);
  EXPECT_LT(phi, 0.637);
}

TEST_F(PouredFillTest, TheBedIsAFunctionOfTheSeedNotOfTheThreads) {
  // Note: with about 500 particles the Simulation steps on one thread
  // (SimulationOptions::min_particles_per_thread = 1000); the pour's batches
  // are drawn on the study's thread either way, and engine/determinism_test
  // covers multi-threaded stepping.
  StudyConfig two = PouredBed();
  two.threads = 2;
  Result<StudyResult> b = RunStudy(two, nullptr, nullptr);
  ASSERT_TRUE(b.ok()) << b.status().message();
  const FinalParticles& fa = R().final_state;
  const FinalParticles& fb = b->final_state;
  ASSERT_EQ(fa.position.size(), fb.position.size());
  EXPECT_EQ(0, std::memcmp(fa.position.data(), fb.position.data(), fa.position.size() * sizeof(Vec3)));
  EXPECT_EQ(0, std::memcmp(fa.velocity.data(), fb.velocity.data(), fa.velocity.size() * sizeof(Vec3)));
  EXPECT_EQ(R().stats.steps, b->stats.steps);
}

TEST(PouredFillErrorsTest, ALidBelowTheInsertionLayerIsRefusedWithTheCount) {
  StudyConfig c = PouredBed();
  c.wall_top = 0.3;  // below the fill height: the bed cannot fit
  c.settle_max_time = 0.1;
  Result<StudyResult> r = RunStudy(c, nullptr, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("reached the lid at z = 0.3 m"), std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("of " + std::to_string(FillCount(c)) + " particles in"),
            std::string::npos)
      << r.status().message();
}

TEST(PouredFillErrorsTest, ANegativeInsertionSpeedBreaksAPrecondition) {
  StudyConfig c = PouredBed();
  c.pour_speed = -1.0;
  Result<StudyResult> r = RunStudy(c, nullptr, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(r.status().message().find("pour_speed"), std::string::npos) << r.status().message();
}

TEST(PouredFillFormulasTest, BatchPeriodIsTheFreeFallOverLayerAndGap) {
  // h = 4.5 d = 0.18 m from v0 = 0.5 m/s: v0 T + g T^2 / 2 = h.
  const double t = bed::PourBatchPeriod(kD, 0.5);
  EXPECT_NEAR(0.5 * t + 0.5 * 9.81 * t * t, 4.5 * kD, 1e-12);
  EXPECT_NEAR(bed::PourBatchPeriod(kD, 0.0), std::sqrt(2 * 4.5 * kD / 9.81), 1e-12);
  // Room for a bed from 0 to 1.0 m at 0.6 as loose as 0.4, plus 4.5 d.
  EXPECT_NEAR(bed::PourWallTop(0.0, 1.0, kD), 1.5 + 0.18, 1e-12);
}

}  // namespace
}  // namespace hxdem
