// The study's analyses (hxdem/analysis.h) against hand-built configurations
// whose answers are known in closed form:
//   - SphereRectVolume: full sphere, half spaces, spherical caps, quarters,
//     disjoint boxes, tilings and a Monte Carlo estimate for random boxes;
//   - FieldAccumulator and AreaAccumulator: simple-cubic lattices of spheres,
//     whose solid fraction is (4/3 pi r^3) / a^3 in every lattice-aligned
//     cell, moving at prescribed velocities;
//   - RtProfile and FluxCounter: hand-made tracers and crossings.
// Units are SI throughout (m, m/s, m^3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "hxdem/analysis.h"
#include "hxdem/particles.h"
#include "hxdem/study.h"
#include "hxdem/vec.h"

namespace hxdem {
namespace {

double SphereVolume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

// Volume of the cap of height h of a sphere of radius r.
double CapVolume(double r, double h) { return M_PI * h * h * (3.0 * r - h) / 3.0; }

// A rectangle far larger than any sphere used here.
constexpr double kBig = 10.0;  // [m]

// ---------------------------------------------------------------------------
// SphereRectVolume

const Vec3 kCentre(0.31, 0.7, 0.52);  // y is irrelevant: the prism spans all y
constexpr double kR = 0.02;           // [m]

// Tolerances: analysis.h promises a relative error about 1e-9 or better for
// a cut sphere and the exact volume for a sphere fully inside. The first
// version (plain 8-point Gauss-Legendre over the whole range) missed both:
// 2.8e-8 inside, 5.4e-5 for a cut normal to x, from the (t* - t)^{3/2}
// behaviour where a slice circle touches an edge. The engine now splits the
// integral there and meets the contract; each check runs at the contract's
// tolerance and, as a coarser regression guard, at the first version's.
constexpr double kContractInsideRel = 1e-9;
constexpr double kContractCutRel = 1e-6;
constexpr double kCurrentInsideRel = 1e-7;
constexpr double kCurrentCutRel = 1e-4;

void ExpectWholeSphere(double rel) {
  const Rect inside{kCentre[0] - 0.05, kCentre[0] + 0.03, kCentre[2] - 0.021, kCentre[2] + 0.2};
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, inside), SphereVolume(kR), rel * SphereVolume(kR));
  // Touching the edges exactly is still fully inside.
  const Rect tight{kCentre[0] - kR, kCentre[0] + kR, kCentre[2] - kR, kCentre[2] + kR};
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, tight), SphereVolume(kR), rel * SphereVolume(kR));
}

void ExpectHalves(double rel) {
  const double half = 0.5 * SphereVolume(kR);
  const double tol = rel * half;
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {kCentre[0], kBig, -kBig, kBig}), half, tol) << "x >= xc";
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, kCentre[0], -kBig, kBig}), half, tol) << "x <= xc";
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, kBig, kCentre[2], kBig}), half, tol) << "z >= zc";
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, kBig, -kBig, kCentre[2]}), half, tol) << "z <= zc";
}

// A plane at distance h from the centre leaves a cap of height r - h on the
// far side; checked for cuts normal to x and to z, on both sides, and for
// the larger part as the complement.
void ExpectCaps(double rel) {
  for (double h : {0.0, 0.003, 0.01, 0.017, 0.0199}) {
    const double cap = CapVolume(kR, kR - h);
    const double rest = SphereVolume(kR) - cap;
    SCOPED_TRACE("h = " + std::to_string(h) + " m");
    EXPECT_NEAR(SphereRectVolume(kCentre, kR, {kCentre[0] + h, kBig, -kBig, kBig}), cap, rel * cap);
    EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, kCentre[0] - h, -kBig, kBig}), cap, rel * cap);
    EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, kBig, kCentre[2] + h, kBig}), cap, rel * cap);
    EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, kBig, -kBig, kCentre[2] - h}), cap, rel * cap);
    EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, kCentre[0] + h, -kBig, kBig}), rest, rel * rest);
    EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, kBig, kCentre[2] - h, kBig}), rest, rel * rest);
  }
}

TEST(SphereRectVolumeTest, SphereFullyInsideIsWholeSphere) { ExpectWholeSphere(kCurrentInsideRel); }
// The contract: exact to rounding (the first version was 2.8e-8 low).
TEST(SphereRectVolumeTest, SphereFullyInsideIsExactToRounding) { ExpectWholeSphere(kContractInsideRel); }

TEST(SphereRectVolumeTest, CutThroughCentreIsHalf) { ExpectHalves(kCurrentInsideRel); }
// The contract (the first version's x-halves were 2.8e-8 low).
TEST(SphereRectVolumeTest, CutThroughCentreIsHalfToRounding) { ExpectHalves(kContractInsideRel); }

TEST(SphereRectVolumeTest, CutAtDistanceHIsSphericalCap) { ExpectCaps(kCurrentCutRel); }
// The contract, 1e-6 (the first version's cuts normal to x were up to 5.4e-5
// off: h = 0.0199 m: 5.4e-5; h = 0.01 m: 1.8e-5).
TEST(SphereRectVolumeTest, CutAtDistanceHIsSphericalCapWithin1e6) { ExpectCaps(kContractCutRel); }

TEST(SphereRectVolumeTest, TwoCutsThroughCentreIsQuarter) {
  const double quarter = 0.25 * SphereVolume(kR);
  const double x = kCentre[0], z = kCentre[2];
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {x, kBig, z, kBig}), quarter, 1e-9 * quarter);
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, x, z, kBig}), quarter, 1e-9 * quarter);
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {x, kBig, -kBig, z}), quarter, 1e-9 * quarter);
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {-kBig, x, -kBig, z}), quarter, 1e-9 * quarter);
}

TEST(SphereRectVolumeTest, DisjointIsZero) {
  const double x = kCentre[0], z = kCentre[2];
  EXPECT_EQ(SphereRectVolume(kCentre, kR, {x + kR + 1e-3, kBig, -kBig, kBig}), 0.0);
  EXPECT_EQ(SphereRectVolume(kCentre, kR, {-kBig, x - kR - 1e-3, -kBig, kBig}), 0.0);
  EXPECT_EQ(SphereRectVolume(kCentre, kR, {-kBig, kBig, z + kR, kBig}), 0.0) << "touching from above";
  EXPECT_EQ(SphereRectVolume(kCentre, kR, {-kBig, kBig, -kBig, z - kR}), 0.0) << "touching from below";
  // Near a corner of the bounding square but outside the sphere itself:
  // (x + 0.9 r, z + 0.9 r) is at 1.27 r from the centre.
  EXPECT_NEAR(SphereRectVolume(kCentre, kR, {x + 0.9 * kR, kBig, z + 0.9 * kR, kBig}), 0.0, 1e-15);
}

// Sum over a 4 x 4 tiling of unequal rectangles covering the sphere.
double TiledVolume(const Vec3& c, double r) {
  const double xs[5] = {c[0] - 1.3 * r, c[0] - 0.55 * r, c[0] + 0.1 * r, c[0] + 0.72 * r, c[0] + 1.05 * r};
  const double zs[5] = {c[2] - 1.01 * r, c[2] - 0.3 * r, c[2], c[2] + 0.45 * r, c[2] + 2.0 * r};
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) sum += SphereRectVolume(c, r, {xs[i], xs[i + 1], zs[k], zs[k + 1]});
  }
  return sum;
}

void ExpectTilingSums(double rel) {
  EXPECT_NEAR(TiledVolume(kCentre, kR), SphereVolume(kR), rel * SphereVolume(kR));
  const double r2 = 0.0137;
  EXPECT_NEAR(TiledVolume(Vec3(-1.2, 0.0, 3.4), r2), SphereVolume(r2), rel * SphereVolume(r2));
}

TEST(SphereRectVolumeTest, TilingSumsToWholeSphere) { ExpectTilingSums(kCurrentInsideRel); }
// The contract (the first version's tile errors did not cancel: 1e-8 low).
TEST(SphereRectVolumeTest, TilingSumsToWholeSphereToRounding) { ExpectTilingSums(kContractInsideRel); }

TEST(SphereRectVolumeTest, RandomBoxesMatchMonteCarlo) {
  // Points uniform in the sphere (rejection from the cube, fixed seed); for
  // each random box the fraction inside estimates the volume with standard
  // deviation V sqrt(p (1 - p) / N). Deterministic: the seed is fixed.
  constexpr int kPoints = 400000;
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> px, pz;
  px.reserve(kPoints);
  pz.reserve(kPoints);
  while (static_cast<int>(px.size()) < kPoints) {
    const double x = u(rng), y = u(rng), z = u(rng);
    if (x * x + y * y + z * z > 1.0) continue;
    px.push_back(kCentre[0] + kR * x);
    pz.push_back(kCentre[2] + kR * z);
  }
  std::uniform_real_distribution<double> edge(-1.3 * kR, 1.3 * kR);
  const double full = SphereVolume(kR);
  for (int b = 0; b < 25; ++b) {
    double x0 = kCentre[0] + edge(rng), x1 = kCentre[0] + edge(rng);
    double z0 = kCentre[2] + edge(rng), z1 = kCentre[2] + edge(rng);
    if (x0 > x1) std::swap(x0, x1);
    if (z0 > z1) std::swap(z0, z1);
    int64_t inside = 0;
    for (int k = 0; k < kPoints; ++k) inside += px[k] >= x0 && px[k] <= x1 && pz[k] >= z0 && pz[k] <= z1;
    const double p = double(inside) / kPoints;
    const double sigma = full * std::sqrt(std::max(p * (1.0 - p), 1.0 / kPoints) / kPoints);
    const double exact = SphereRectVolume(kCentre, kR, {x0, x1, z0, z1});
    EXPECT_NEAR(exact, p * full, 4.0 * sigma) << "box " << b << ": x " << x0 << ".." << x1 << ", z " << z0
                                             << ".." << z1;
    EXPECT_GE(exact, 0.0);
    EXPECT_LE(exact, full * (1.0 + 1e-12));
  }
}

// ---------------------------------------------------------------------------
// DiscRectArea: the tube cross-section inside an area.

constexpr double kTubeX = 1.2, kTubeZ = 0.3, kTubeR = 0.06;  // [m]
// Exact up to rounding (closed form): 1e-13 of the disc's area.
constexpr double kDiscTol = 1e-13 * M_PI * kTubeR * kTubeR;

double DiscArea(const Rect& r) { return DiscRectArea(kTubeX, kTubeZ, kTubeR, r); }

// The segment of a disc of radius R beyond a chord at distance s from the
// centre: R^2 acos(s / R) - s sqrt(R^2 - s^2).
double Segment(double s) { return kTubeR * kTubeR * std::acos(s / kTubeR) - s * std::sqrt(kTubeR * kTubeR - s * s); }

TEST(DiscRectAreaTest, WholeHalvesAndQuartersOfTheDisc) {
  const double disc = M_PI * kTubeR * kTubeR;
  EXPECT_NEAR(DiscArea({-kBig, kBig, -kBig, kBig}), disc, kDiscTol);
  EXPECT_NEAR(DiscArea({kTubeX - kTubeR, kTubeX + kTubeR, kTubeZ - kTubeR, kTubeZ + kTubeR}), disc, kDiscTol)
      << "the bounding square";
  EXPECT_NEAR(DiscArea({kTubeX, kBig, -kBig, kBig}), disc / 2, kDiscTol) << "x >= xc";
  EXPECT_NEAR(DiscArea({-kBig, kBig, -kBig, kTubeZ}), disc / 2, kDiscTol) << "z <= zc";
  EXPECT_NEAR(DiscArea({kTubeX, kBig, kTubeZ, kBig}), disc / 4, kDiscTol) << "one quadrant";
  EXPECT_NEAR(DiscArea({-kBig, kTubeX, kTubeZ, kBig}), disc / 4, kDiscTol) << "another";
}

TEST(DiscRectAreaTest, ChordsCutSegments) {
  for (double s : {0.0, 0.01, 0.03, 0.05, 0.0599}) {
    SCOPED_TRACE("chord at " + std::to_string(s) + " m from the centre");
    EXPECT_NEAR(DiscArea({kTubeX + s, kBig, -kBig, kBig}), Segment(s), kDiscTol) << "right of x = xc + s";
    EXPECT_NEAR(DiscArea({-kBig, kTubeX - s, -kBig, kBig}), Segment(s), kDiscTol) << "left of x = xc - s";
    EXPECT_NEAR(DiscArea({-kBig, kBig, kTubeZ + s, kBig}), Segment(s), kDiscTol) << "above z = zc + s";
    EXPECT_NEAR(DiscArea({-kBig, kBig, -kBig, kTubeZ - s}), Segment(s), kDiscTol) << "below z = zc - s";
    // A band |x - xc| < s: the disc less two segments.
    EXPECT_NEAR(DiscArea({kTubeX - s, kTubeX + s, -kBig, kBig}), M_PI * kTubeR * kTubeR - 2 * Segment(s), kDiscTol);
  }
}

TEST(DiscRectAreaTest, ASquareInsideTheDiscIsItsOwnArea) {
  // The square inscribed in the circle (its corners on it) lies wholly
  // inside: its own area, 2 R^2.
  const double h = kTubeR / std::sqrt(2.0);
  EXPECT_NEAR(DiscArea({kTubeX - h, kTubeX + h, kTubeZ - h, kTubeZ + h}), 2 * kTubeR * kTubeR, kDiscTol);
  // [0, R] x [0, R] in the centre's frame is one quadrant.
  EXPECT_NEAR(DiscArea({kTubeX, kTubeX + kTubeR, kTubeZ, kTubeZ + kTubeR}), M_PI * kTubeR * kTubeR / 4, kDiscTol);
}

TEST(DiscRectAreaTest, TouchingOrApartIsZero) {
  // The default voidage areas touch their own tube along an edge (beside) or
  // at a point (below). An edge computed as xc + R may lie an ulp inside the
  // circle: a sliver of about (1e-17 m)^(3/2) x sqrt(R), far below a bit of
  // the area it is taken from (AreaAccumulator's bitwise test below).
  const double tol = 1e-20;  // [m^2]
  EXPECT_NEAR(DiscArea({kTubeX + kTubeR, kTubeX + kTubeR + 0.08, kTubeZ - kTubeR, kTubeZ + kTubeR}), 0.0, tol);
  EXPECT_NEAR(DiscArea({kTubeX - kTubeR - 0.08, kTubeX - kTubeR, kTubeZ - kTubeR, kTubeZ + kTubeR}), 0.0, tol);
  EXPECT_NEAR(DiscArea({kTubeX - kTubeR, kTubeX + kTubeR, kTubeZ - kTubeR - 0.06, kTubeZ - kTubeR}), 0.0, tol);
  // Exactly on the circle's bounds, and apart: exactly 0.
  EXPECT_EQ(DiscRectArea(0.0, 0.0, 0.5, {0.5, 1.0, -0.5, 0.5}), 0.0);
  EXPECT_EQ(DiscRectArea(0.0, 0.0, 0.5, {-0.5, 0.5, -1.0, -0.5}), 0.0);
  EXPECT_EQ(DiscArea({kTubeX + 0.05, kTubeX + 0.1, kTubeZ + 0.05, kTubeZ + 0.1}), 0.0) << "beyond the arc";
  EXPECT_EQ(DiscArea({0.0, 0.5, 0.0, 0.1}), 0.0) << "far away";
}

TEST(DiscRectAreaTest, RandomRectanglesMatchAFineMidpointSum) {
  // A 4000 x 4000 midpoint sum over the disc's bounding square: the error of
  // counting cells by their centres is about the perimeter inside the
  // rectangle times a cell, here under 2 cell widths x 2 pi R, 1.2e-5 of
  // the disc. Deterministic: the seed is fixed.
  constexpr int kN = 4000;
  const double cell = 2 * kTubeR / kN;
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> edge(-1.3 * kTubeR, 1.3 * kTubeR);
  for (int b = 0; b < 12; ++b) {
    double x0 = edge(rng), x1 = edge(rng), z0 = edge(rng), z1 = edge(rng);
    if (x0 > x1) std::swap(x0, x1);
    if (z0 > z1) std::swap(z0, z1);
    int64_t inside = 0;
    for (int i = 0; i < kN; ++i) {
      const double u = -kTubeR + (i + 0.5) * cell;
      if (u < x0 || u > x1) continue;
      for (int k = 0; k < kN; ++k) {
        const double w = -kTubeR + (k + 0.5) * cell;
        inside += w >= z0 && w <= z1 && u * u + w * w <= kTubeR * kTubeR;
      }
    }
    const double sum = inside * cell * cell;
    const double tol = 2 * cell * (2 * M_PI * kTubeR + 2 * (x1 - x0) + 2 * (z1 - z0));
    EXPECT_NEAR(DiscArea({kTubeX + x0, kTubeX + x1, kTubeZ + z0, kTubeZ + z1}), sum, tol)
        << "rectangle " << b << ": x " << x0 << ".." << x1 << ", z " << z0 << ".." << z1 << " about the centre";
  }
}

// ---------------------------------------------------------------------------
// Lattices for the accumulators.

constexpr double kA = 0.05;           // lattice spacing = cell size [m]
constexpr double kLatticeR = 0.024;   // sphere radius [m]: solid fraction 0.463
constexpr int kNy = 2;                // spheres along the depth
constexpr double kDepth = kNy * kA;   // [m]
constexpr double kDensity = 1000.0;   // [kg/m^3]

double LatticeSolidFraction(double r) { return SphereVolume(r) / (kA * kA * kA); }

// Spheres at ((i + 0.5 + shift) a, (j + 0.5) a, (k + 0.5 + shift) a) for i in
// [i0, i1), k in [k0, k1), j in [0, kNy). With shift = 0 every sphere lies in
// one cell; with shift = 0.5 it straddles four.
void AddLattice(ParticleStore& p, int i0, int i1, int k0, int k1, double shift, double r, double density,
                const Vec3& v) {
  for (int k = k0; k < k1; ++k) {
    for (int j = 0; j < kNy; ++j) {
      for (int i = i0; i < i1; ++i) {
        const Vec3 x((i + 0.5 + shift) * kA, (j + 0.5) * kA, (k + 0.5 + shift) * kA);
        p.Add(static_cast<int64_t>(p.size()), x, r, density, 0);
        p.v.back() = v;
      }
    }
  }
}

// ---------------------------------------------------------------------------
// FieldAccumulator

constexpr int kNx = 6, kNz = 5;

TEST(FieldAccumulatorTest, CubicLatticeSolidFractionInEveryAlignedCell) {
  ParticleStore p;
  AddLattice(p, 0, kNx, 0, kNz, 0.0, kLatticeR, kDensity, Vec3::Zero());
  FieldAccumulator acc(kNx, kNz, 0.0, 0.0, kA, kA, kDepth);
  acc.Sample(p, 1.0);
  acc.Sample(p, 1.0);
  EXPECT_EQ(acc.samples(), 2);
  const FieldGrid g = acc.Finish(0.1);
  ASSERT_EQ(g.nx, kNx);
  ASSERT_EQ(g.nz, kNz);
  EXPECT_DOUBLE_EQ(g.dx, kA);
  EXPECT_DOUBLE_EQ(g.dz, kA);
  EXPECT_EQ(g.samples, 2);
  ASSERT_EQ(g.solid_fraction.size(), size_t(kNx * kNz));
  const double phi = LatticeSolidFraction(kLatticeR);
  for (size_t c = 0; c < g.solid_fraction.size(); ++c) {
    EXPECT_NEAR(g.solid_fraction[c], phi, 1e-6 * phi) << "cell " << c;
  }
}

TEST(FieldAccumulatorTest, StraddlingLatticeSolidFractionInInteriorCells) {
  // Sphere centres on cell corners: each sphere is split into four quarters,
  // so an interior cell still holds one sphere's volume per depth slice. The
  // lattice extends one spacing beyond the grid on every side, so every cell
  // is interior.
  ParticleStore p;
  AddLattice(p, -1, kNx + 1, -1, kNz + 1, 0.5, kLatticeR, kDensity, Vec3::Zero());
  FieldAccumulator acc(kNx, kNz, 0.0, 0.0, kA, kA, kDepth);
  acc.Sample(p, 1.0);
  const FieldGrid g = acc.Finish(0.1);
  const double phi = LatticeSolidFraction(kLatticeR);
  for (size_t c = 0; c < g.solid_fraction.size(); ++c) {
    EXPECT_NEAR(g.solid_fraction[c], phi, 1e-6 * phi) << "cell " << c;
  }
}

// Cells much finer than a sphere (d/8 here: a sphere spans up to 9 x 9 = 81
// cells) still get all of its volume: the total solid volume over the grid
// equals the spheres' volume (all inside the grid). (With a fixed 16 overlap
// slots per particle 84 % of the volume was lost at this cell size.)
TEST(FieldAccumulatorTest, CellsFinerThanASphereKeepEveryOverlap) {
  ParticleStore p;
  AddLattice(p, 1, 3, 1, 3, 0.0, kLatticeR, kDensity, Vec3::Zero());  // 2 x 2 x kNy spheres
  const double h = 2.0 * kLatticeR / 8.0;  // cell size [m]
  const int nx = static_cast<int>(std::lround(4 * kA / h)), nz = nx;
  FieldAccumulator acc(nx, nz, 0.0, 0.0, h, h, kDepth);
  acc.Sample(p, 1.0);
  const FieldGrid g = acc.Finish(0.1);
  double total = 0.0;
  for (double f : g.solid_fraction) total += f * h * h * kDepth;
  const double expected = double(p.size()) * SphereVolume(kLatticeR);
  RecordProperty("solid_volume_ratio", std::to_string(total / expected));
  EXPECT_NEAR(total, expected, 1e-6 * expected);
}

TEST(FieldAccumulatorTest, UniformVelocityIsReportedScaledInEveryOccupiedCell) {
  // Spheres in the lower three rows only: the upper rows stay empty.
  const double vx = 0.75, vz = -1.25, scale = 0.25;  // simulated [m/s], 1 / K
  ParticleStore p;
  AddLattice(p, -1, kNx + 1, -1, 2, 0.5, kLatticeR, kDensity, Vec3(vx, 0.3, vz));
  FieldAccumulator acc(kNx, kNz, 0.0, 0.0, kA, kA, kDepth);
  acc.Sample(p, scale);
  const FieldGrid g = acc.Finish(0.1);
  for (int k = 0; k < kNz; ++k) {
    for (int i = 0; i < kNx; ++i) {
      const size_t c = size_t(k) * kNx + i;
      SCOPED_TRACE("cell i " + std::to_string(i) + " k " + std::to_string(k));
      if (k <= 2) {  // rows 0..1 full, row 2 holds the lower halves of the top spheres
        EXPECT_GT(g.solid_fraction[c], 0.0);
        EXPECT_NEAR(g.vx[c], vx * scale, 1e-12);
        EXPECT_NEAR(g.vz[c], vz * scale, 1e-12);
        EXPECT_EQ(g.slow_cell[c], 0) << "a uniform flow has no slow cells";
      } else {
        EXPECT_EQ(g.solid_fraction[c], 0.0);
        EXPECT_EQ(g.vx[c], 0.0);
        EXPECT_EQ(g.vz[c], 0.0);
        EXPECT_EQ(g.slow_cell[c], 0) << "an empty cell is not slow";
      }
    }
  }
}

TEST(FieldAccumulatorTest, TwoPopulationsGiveMassWeightedMean) {
  // In every cell one sphere of each population (depth slices j = 0 and 1),
  // same size, densities 1000 and 3000 kg/m^3: the mean weights B three times.
  ParticleStore p;
  const Vec3 va(1.0, 0, -2.0), vb(-1.0, 0, -4.0);
  for (int k = 0; k < kNz; ++k) {
    for (int i = 0; i < kNx; ++i) {
      p.Add(int64_t(p.size()), Vec3((i + 0.5) * kA, 0.5 * kA, (k + 0.5) * kA), kLatticeR, 1000.0, 0);
      p.v.back() = va;
      p.Add(int64_t(p.size()), Vec3((i + 0.5) * kA, 1.5 * kA, (k + 0.5) * kA), kLatticeR, 3000.0, 0);
      p.v.back() = vb;
    }
  }
  FieldAccumulator acc(kNx, kNz, 0.0, 0.0, kA, kA, kDepth);
  acc.Sample(p, 1.0);
  const FieldGrid g = acc.Finish(0.1);
  const Vec3 mean = (1000.0 * va + 3000.0 * vb) / 4000.0;  // (-0.5, 0, -3.5)
  for (size_t c = 0; c < g.vx.size(); ++c) {
    EXPECT_NEAR(g.vx[c], mean[0], 1e-12) << "cell " << c;
    EXPECT_NEAR(g.vz[c], mean[2], 1e-12) << "cell " << c;
    // Solid fraction counts volume, not mass.
    EXPECT_NEAR(g.solid_fraction[c], LatticeSolidFraction(kLatticeR), 1e-6);
  }
}

TEST(FieldAccumulatorTest, SlowCellsAreThoseBelowThresholdOfBulk) {
  // Columns of cells moving down at these speeds [m/s]. Bulk (mass-weighted
  // over cells with solid fraction > 0.3, here all, equal masses) is the
  // mean 5.05 / 6 = 0.8417; with threshold 0.1 a cell is slow below 0.7575.
  const double speed[kNx] = {0.5, 0.7, 0.85, 1.0, 1.0, 1.0};
  const int expected_slow[kNx] = {1, 1, 0, 0, 0, 0};
  ParticleStore p;
  for (int i = 0; i < kNx; ++i) {
    AddLattice(p, i, i + 1, 0, kNz, 0.0, kLatticeR, kDensity, Vec3(0, 0, -speed[i]));
  }
  FieldAccumulator acc(kNx, kNz, 0.0, 0.0, kA, kA, kDepth);
  acc.Sample(p, 1.0);
  const FieldGrid g = acc.Finish(0.1);
  for (int k = 0; k < kNz; ++k) {
    for (int i = 0; i < kNx; ++i) {
      const size_t c = size_t(k) * kNx + i;
      EXPECT_NEAR(g.vz[c], -speed[i], 1e-12);
      EXPECT_EQ(g.slow_cell[c], expected_slow[i]) << "column " << i << " at " << speed[i] << " m/s";
    }
  }
  // A larger threshold (0.2: slow below 0.6733) leaves only the slowest column.
  const FieldGrid g2 = acc.Finish(0.2);
  for (int i = 0; i < kNx; ++i) EXPECT_EQ(g2.slow_cell[i], i == 0 ? 1 : 0) << "column " << i;
}

// ---------------------------------------------------------------------------
// AreaAccumulator

TEST(AreaAccumulatorTest, CubicLatticeVoidageAndVelocity) {
  const double vx = -0.2, vz = -0.6, scale = 0.5;
  ParticleStore p;
  AddLattice(p, 0, kNx, 0, kNz, 0.0, kLatticeR, kDensity, Vec3(vx, 0, vz));
  // Two lattice-aligned rectangles (2 x 1 and 2 x 2 cells) and an empty one.
  std::vector<NamedArea> areas = {
      {"two rects", {{0.0, 2 * kA, 0.0, kA}, {3 * kA, 5 * kA, 2 * kA, 4 * kA}}},
      {"whole lattice", {{0.0, kNx * kA, 0.0, kNz * kA}}},
      {"empty", {{0.0, kNx * kA, 10.0, 11.0}}},
  };
  AreaAccumulator acc(areas, kDepth, kNx * kA);
  for (int s = 0; s < 5; ++s) acc.Sample(p, scale);

  const std::vector<RegionVelocity> rv = acc.Velocities(10);
  ASSERT_EQ(rv.size(), 3u);
  const double phi = LatticeSolidFraction(kLatticeR);
  EXPECT_EQ(rv[0].name, "two rects");
  EXPECT_NEAR(rv[0].area, 2 * kA * kA + 4 * kA * kA, 1e-15) << "per-rect areas summed";
  EXPECT_NEAR(rv[1].area, kNx * kNz * kA * kA, 1e-15);
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(rv[a].vx, vx * scale, 1e-12) << rv[a].name;
    EXPECT_NEAR(rv[a].vz, vz * scale, 1e-12) << rv[a].name;
    EXPECT_NEAR(rv[a].solid_fraction, phi, 1e-6 * phi) << rv[a].name;
  }
  for (int a = 0; a < 2; ++a) {
    EXPECT_EQ(rv[a].samples, 5);
    EXPECT_NEAR(rv[a].vz_std_error, 0.0, 1e-15) << "identical samples";
    EXPECT_NEAR(rv[a].solid_fraction_std_error, 0.0, 1e-15);
  }
  // An area no particle ever entered has no velocity (NaN, not a fake 0).
  EXPECT_TRUE(std::isnan(rv[2].vx));
  EXPECT_TRUE(std::isnan(rv[2].vz));
  EXPECT_TRUE(std::isnan(rv[2].vz_std_error));
  EXPECT_EQ(rv[2].solid_fraction, 0.0);

  const std::vector<VoidageResult> vr = acc.Voidages(10);
  ASSERT_EQ(vr.size(), 3u);
  for (int a = 0; a < 2; ++a) {
    EXPECT_EQ(vr[a].name, areas[a].name);
    EXPECT_EQ(vr[a].samples, 5);
    EXPECT_NEAR(vr[a].voidage, 1.0 - phi, 1e-6 * phi) << vr[a].name;
    EXPECT_NEAR(vr[a].std_error, 0.0, 1e-15) << "identical samples";
  }
  EXPECT_NEAR(vr[2].voidage, 1.0, 1e-15) << "an area without particles is all void";
}

// A lattice filling a bed 0 <= x <= kNx a (its side walls): a rectangle
// reaching a cell past each wall divides the solids by the part inside the
// walls, so it reads the lattice's solid fraction, not 6/8 of it.
TEST(AreaAccumulatorTest, TheSolidFractionCountsOnlyTheAreaInsideTheWalls) {
  ParticleStore p;
  AddLattice(p, 0, kNx, 0, kNz, 0.0, kLatticeR, kDensity, Vec3::Zero());
  const double width = kNx * kA;
  const std::vector<NamedArea> areas = {{"past both walls", {{-kA, width + kA, 0.0, kA}}},
                                        {"outside", {{width + kA, width + 2 * kA, 0.0, kA}}}};
  AreaAccumulator acc(areas, kDepth, width);
  acc.Sample(p, 1.0);
  const std::vector<RegionVelocity> rv = acc.Velocities(1);
  EXPECT_NEAR(rv[0].area, width * kA, 1e-15) << "the area inside the walls";
  EXPECT_NEAR(rv[0].solid_fraction, LatticeSolidFraction(kLatticeR), 1e-6);
  EXPECT_EQ(rv[1].area, 0.0);
  EXPECT_EQ(rv[1].solid_fraction, 0.0) << "no area inside: no solids, not a division by zero";
}

// A tube of radius 2 a lying on the lattice's top, inside an area that
// reaches 4 a above it: the area measured is the rectangle less the tube's
// cross-section (no solids can be there), so the area reads the lattice's
// solids over the part that can hold them. Without the tube the same
// rectangle counts the tube as void.
TEST(AreaAccumulatorTest, TheSolidFractionLeavesOutTheTubesCrossSection) {
  ParticleStore p;
  AddLattice(p, 0, kNx, 0, kNz, 0.0, kLatticeR, kDensity, Vec3::Zero());
  const double width = kNx * kA, top = kNz * kA, rt = 2 * kA;
  const std::vector<NamedArea> areas = {{"lattice and tube", {{0.0, width, 0.0, top + 2 * rt}}}};
  const std::vector<TubeSpec> tubes = {{width / 2, top + rt, rt}};
  AreaAccumulator with(areas, kDepth, width, tubes), without(areas, kDepth, width);
  with.Sample(p, 1.0);
  without.Sample(p, 1.0);
  const double solids = LatticeSolidFraction(kLatticeR) * width * top;  // per unit depth
  const double rect = width * (top + 2 * rt), tube = M_PI * rt * rt;
  const std::vector<RegionVelocity> w = with.Velocities(1), wo = without.Velocities(1);
  EXPECT_NEAR(w[0].area, rect - tube, 1e-15);
  EXPECT_NEAR(wo[0].area, rect, 1e-15);
  // SphereRectVolume's contract: 1e-9 of a sphere inside, 1e-6 cut.
  EXPECT_NEAR(w[0].solid_fraction, solids / (rect - tube), 1e-6);
  EXPECT_NEAR(with.Voidages(1)[0].voidage, 1.0 - solids / (rect - tube), 1e-6);
  EXPECT_NEAR(without.Voidages(1)[0].voidage, 1.0 - solids / rect, 1e-6);
}

// The default voidage areas touch their own tube along an edge or at a
// point: giving the accumulator the tubes leaves their area bitwise as it was
// (the paper and quick cases' voidages do not move).
TEST(AreaAccumulatorTest, ATubeThatOnlyTouchesAnAreaLeavesItBitwiseAsItWas) {
  const std::vector<NamedArea> areas = {
      {"beside", {{0.8649999999999999, 0.9449999999999998, 0.075, 0.195}, {1.065, 1.145, 0.075, 0.195}}},
      {"below", {{0.9449999999999998, 1.065, 0.015, 0.075}}}};
  const std::vector<TubeSpec> tubes = {{1.005, 0.135, 0.06}, {1.005, 0.405, 0.06}};
  AreaAccumulator with(areas, kDepth, 3.0, tubes), without(areas, kDepth, 3.0);
  for (size_t a = 0; a < areas.size(); ++a) EXPECT_EQ(with.Velocities(1)[a].area, without.Velocities(1)[a].area);
}

TEST(AreaAccumulatorTest, StandardErrorFromBatchMeans) {
  // Ten samples of a lattice with radii r_k: ten batches of one sample each,
  // so the standard error is the plain standard error of the ten fractions.
  const std::vector<NamedArea> areas = {{"lattice", {{0.0, kNx * kA, 0.0, kNz * kA}}}};
  AreaAccumulator acc(areas, kDepth, kNx * kA);
  std::vector<double> phi;
  for (int s = 0; s < 10; ++s) {
    const double r = 0.015 + 0.001 * ((s * 7) % 10);
    ParticleStore p;
    AddLattice(p, 0, kNx, 0, kNz, 0.0, r, kDensity, Vec3::Zero());
    acc.Sample(p, 1.0);
    phi.push_back(LatticeSolidFraction(r));
  }
  double mean = 0.0;
  for (double f : phi) mean += f / phi.size();
  double var = 0.0;
  for (double f : phi) var += (f - mean) * (f - mean) / (phi.size() - 1);
  const VoidageResult v = acc.Voidages(10)[0];
  EXPECT_EQ(v.samples, 10);
  EXPECT_NEAR(v.voidage, 1.0 - mean, 1e-7);
  EXPECT_NEAR(v.std_error, std::sqrt(var / phi.size()), 1e-6 * std::sqrt(var / phi.size()));
}

TEST(AreaAccumulatorTest, VelocityAndSolidFractionErrorsFromBatchMeans) {
  // Ten samples of one lattice moving at vz_k: the mass per sample is the
  // same, so with ten batches the error of vz is the plain standard error of
  // the ten vz_k; the solid fraction is constant (error 0).
  const std::vector<NamedArea> areas = {{"lattice", {{0.0, kNx * kA, 0.0, kNz * kA}}}};
  AreaAccumulator acc(areas, kDepth, kNx * kA);
  std::vector<double> vz;
  for (int s = 0; s < 10; ++s) {
    vz.push_back(-1e-3 * (1.0 + 0.1 * ((s * 3) % 10)));
    ParticleStore p;
    AddLattice(p, 0, kNx, 0, kNz, 0.0, kLatticeR, kDensity, Vec3(0.0, 0, vz.back()));
    acc.Sample(p, 1.0);
  }
  double mean = 0.0;
  for (double v : vz) mean += v / vz.size();
  double var = 0.0;
  for (double v : vz) var += (v - mean) * (v - mean) / (vz.size() - 1);
  const RegionVelocity r = acc.Velocities(10)[0];
  EXPECT_EQ(r.samples, 10);
  EXPECT_NEAR(r.vz, mean, 1e-15);
  EXPECT_NEAR(r.vz_std_error, std::sqrt(var / vz.size()), 1e-9 * std::sqrt(var / vz.size()));
  EXPECT_NEAR(r.vx_std_error, 0.0, 1e-18);
  EXPECT_NEAR(r.solid_fraction_std_error, 0.0, 1e-12);
  // Fewer than 2 batches: no error.
  EXPECT_TRUE(std::isnan(acc.Velocities(1)[0].vz_std_error));
  EXPECT_TRUE(std::isnan(acc.Voidages(1)[0].std_error));
}

// ---------------------------------------------------------------------------
// Batch means

// Mean over `series` series of the squared batch-means error of `draw`'s
// samples, and of the naive (independent-samples) squared error.
template <class Draw>
std::pair<double, double> MeanSquaredErrors(int series, int n, int batches, Draw draw) {
  double batch = 0.0, naive = 0.0;
  std::vector<double> x(n);
  for (int s = 0; s < series; ++s) {
    draw(x);
    const double se = BatchMeansError(x, batches);
    batch += se * se / series;
    double mean = 0.0;
    for (double v : x) mean += v / n;
    double var = 0.0;
    for (double v : x) var += (v - mean) * (v - mean) / (n - 1);
    naive += var / n / series;
  }
  return {batch, naive};
}

TEST(BatchMeansTest, IndependentSamplesGiveSigmaOverRootN) {
  // i.i.d. normal, sigma = 2: the variance of the mean of n samples is
  // sigma^2 / n, and the batch-means estimate of it is unbiased. Over 400
  // series its mean has a relative scatter of sqrt(2 / 9) / 20 = 2.4 % (9
  // degrees of freedom each): 8 % is over 3 of those.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(1.5, 2.0);
  const int n = 1000;
  const auto [batch, naive] = MeanSquaredErrors(400, n, 10, [&](std::vector<double>& x) {
    for (double& v : x) v = normal(rng);
  });
  const double expected = 4.0 / n;
  EXPECT_NEAR(batch / expected, 1.0, 0.08);
  EXPECT_NEAR(naive / expected, 1.0, 0.03);  // the naive error is right here
}

TEST(BatchMeansTest, Ar1SeriesIsCorrectedWhereTheNaiveErrorIsNot) {
  // x_t = rho x_{t-1} + e_t, rho = 0.9, var(e) = 1, started stationary:
  // var(x) = 1 / (1 - rho^2), and the variance of the mean of n samples is
  // var(x) / n [1 + 2 sum_{k=1}^{n-1} (1 - k / n) rho^k], about 19 x the
  // naive var(x) / n. Ten batches of 2,000 samples (correlation time about
  // 19 samples): the batch-means bias is of order 19 / 2000, 1 %; over 200
  // series the mean's relative scatter is sqrt(2 / 9) / sqrt(200) = 3.3 %.
  const double rho = 0.9;
  const int n = 20000;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double var_x = 1.0 / (1.0 - rho * rho);
  const auto [batch, naive] = MeanSquaredErrors(200, n, 10, [&](std::vector<double>& x) {
    double v = normal(rng) * std::sqrt(var_x);
    for (double& e : x) e = v = rho * v + normal(rng);
  });
  double sum = 0.0, rk = 1.0;
  for (int k = 1; k < n; ++k) {
    rk *= rho;
    sum += (1.0 - static_cast<double>(k) / n) * rk;
  }
  const double expected = var_x / n * (1.0 + 2.0 * sum);
  EXPECT_NEAR(batch / expected, 1.0, 0.12);
  EXPECT_LT(naive / expected, 0.07) << "the naive error underestimates by about sqrt(19)";
  // Batches shorter than the correlation (1,000 of 20 samples) underestimate too.
  std::vector<double> x(n);
  double v = 0.0;
  for (double& e : x) e = v = rho * v + normal(rng);
  const double short_batches = BatchMeansError(x, 1000);
  EXPECT_LT(short_batches * short_batches / expected, 0.9);
}

TEST(BatchMeansTest, RatioOfSumsPerBatch) {
  // Two batches: ratios (1 + 2) / (1 + 1) = 1.5 and (3 + 4) / (2 + 2) = 1.75
  // about the whole 10 / 6: SE = sqrt(((1.5 - 5/3)^2 + (1.75 - 5/3)^2) / 1 / 2).
  const double whole = 10.0 / 6.0;
  const double se = std::sqrt((std::pow(1.5 - whole, 2) + std::pow(1.75 - whole, 2)) / 2.0);
  EXPECT_NEAR(RatioBatchMeansError({1, 2, 3, 4}, {1, 1, 2, 2}, 2), se, 1e-15);
  // A batch whose denominator is zero is left out: two of three remain.
  EXPECT_NEAR(RatioBatchMeansError({1, 2, 0, 0, 3, 4}, {1, 1, 0, 0, 2, 2}, 3), se, 1e-15);
  EXPECT_TRUE(std::isnan(RatioBatchMeansError({1, 2}, {0, 0}, 2)));
  EXPECT_TRUE(std::isnan(BatchMeansError({1.0}, 10))) << "one sample: no error";
}

TEST(BatchMeansTest, BatchRuleKeepsBatchesLongerThanTheCorrelationTime) {
  const double tau = 0.04 / 6e-4;  // d / v_b = 66.7 s
  EXPECT_EQ(ErrorBatches(47, 465.0, tau), 6) << "465 s hold 6.97 correlation times";
  EXPECT_EQ(ErrorBatches(541, 1080.0, tau), 10) << "capped at kMaxErrorBatches";
  EXPECT_EQ(ErrorBatches(5, 1080.0, tau), 5) << "at most one batch per sample";
  EXPECT_EQ(ErrorBatches(14, 130.0, tau), 1) << "below 2: the errors are NaN";
  EXPECT_EQ(ErrorBatches(1, 1000.0, tau), 0);
  EXPECT_EQ(ErrorBatches(40, 3.0 * tau, tau), 3) << "exactly three correlation times";
  EXPECT_EQ(ErrorBatches(30, 300.0, 0.0), 10) << "no correlation time: the cap";
}

// ---------------------------------------------------------------------------
// BedSurfaceHeight

TEST(BedSurfaceHeightTest, LowestColumnTopAndPerchedSphereIgnored) {
  // Width 0.6 m, columns at least 0.2 m wide: three columns [0, 0.2),
  // [0.2, 0.4), [0.4, 0.6]. Tops (z + r) 0.52, 0.47 (the dip), 0.55; a sphere
  // perched on the first column at 0.60 raises that column only.
  ParticleStore p;
  const double r = 0.02;
  p.Add(0, Vec3(0.05, 0.05, 0.50), r, kDensity, 0);
  p.Add(1, Vec3(0.15, 0.05, 0.30), r, kDensity, 0);
  p.Add(2, Vec3(0.25, 0.05, 0.45), r, kDensity, 0);
  p.Add(3, Vec3(0.45, 0.05, 0.53), r, kDensity, 0);
  p.Add(4, Vec3(0.60, 0.05, 0.10), r, kDensity, 0);  // on the right edge: the last column
  EXPECT_DOUBLE_EQ(BedSurfaceHeight(p, 0.6, 0.2), 0.47);
  p.Add(5, Vec3(0.10, 0.05, 0.58), r, kDensity, 0);  // perched on column 1
  EXPECT_DOUBLE_EQ(BedSurfaceHeight(p, 0.6, 0.2), 0.47);
  p.x[2][2] = 0.56;  // the dip filled: now the right column (0.55) is the lowest
  EXPECT_DOUBLE_EQ(BedSurfaceHeight(p, 0.6, 0.2), 0.55);
  // 0.25 m columns: two of 0.3 m; the sphere outside the width counts nowhere.
  p.Add(6, Vec3(-0.1, 0.05, 2.0), r, kDensity, 0);
  EXPECT_DOUBLE_EQ(BedSurfaceHeight(p, 0.6, 0.25), 0.55);
}

TEST(BedSurfaceHeightTest, AnEmptyColumnIsBelowEverything) {
  ParticleStore p;
  p.Add(0, Vec3(0.05, 0.05, 0.50), 0.02, kDensity, 0);
  EXPECT_EQ(BedSurfaceHeight(p, 0.6, 0.2), -std::numeric_limits<double>::infinity());
}

// ---------------------------------------------------------------------------
// RtProfile

TracerResidence Tracer(int64_t id, double x0, double rt) { return {id, x0, rt * 100.0, rt}; }

TEST(RtProfileTest, CountsMeanMinMaxPerBin) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<TracerResidence> tracers = {
      Tracer(1, 0.5, 0.9), Tracer(2, 0.2, 1.1), Tracer(3, 0.0, 1.0),   // bin L (x0 = 0 is inside)
      Tracer(4, 0.7, nan),                                             // did not leave: ignored
      Tracer(5, 1.0, 0.8), Tracer(6, 1.5, 1.3),                        // bin C (1.0 starts it)
      Tracer(7, 4.0, 1.2),                                             // right edge: last bin
      Tracer(8, -0.1, 5.0), Tracer(9, 4.1, 5.0),                       // outside: ignored
  };
  const std::vector<RtBin> bins = RtProfile(tracers, {0.0, 1.0, 2.0, 3.0, 4.0}, {"L", "C", "E", "R"});
  ASSERT_EQ(bins.size(), 4u);
  EXPECT_EQ(bins[0].label, "L");
  EXPECT_EQ(bins[1].label, "C");
  EXPECT_EQ(bins[2].label, "E");
  EXPECT_EQ(bins[3].label, "R");
  EXPECT_DOUBLE_EQ(bins[1].x0, 1.0);
  EXPECT_DOUBLE_EQ(bins[1].x1, 2.0);

  EXPECT_EQ(bins[0].count, 3);
  EXPECT_NEAR(bins[0].mean, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(bins[0].min, 0.9);
  EXPECT_DOUBLE_EQ(bins[0].max, 1.1);

  EXPECT_EQ(bins[1].count, 2);
  EXPECT_NEAR(bins[1].mean, 1.05, 1e-12);
  EXPECT_DOUBLE_EQ(bins[1].min, 0.8);
  EXPECT_DOUBLE_EQ(bins[1].max, 1.3);

  EXPECT_EQ(bins[2].count, 0);
  EXPECT_TRUE(std::isnan(bins[2].mean)) << "empty bin";
  EXPECT_TRUE(std::isnan(bins[2].min));
  EXPECT_TRUE(std::isnan(bins[2].max));

  EXPECT_EQ(bins[3].count, 1);
  EXPECT_DOUBLE_EQ(bins[3].mean, 1.2);
}

// Tracers still inside at the stop are not dropped: each bin counts them, and
// mean_censored_at_stop includes them at the stop time (here RT 2.0), a lower
// bound of the bin's true mean.
TEST(RtProfileTest, CensoredTracersAreCountedPerBinAndIncludedAtTheStop) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<TracerResidence> tracers = {
      Tracer(1, 0.5, 0.9), Tracer(2, 0.2, 1.1), Tracer(3, 0.7, nan),  // bin 0: 2 left, 1 inside
      Tracer(4, 1.5, nan), Tracer(5, 1.6, nan),                       // bin 1: none left
      Tracer(6, 2.5, 1.0),                                            // bin 2: none censored
  };
  const std::vector<RtBin> bins = RtProfile(tracers, {0.0, 1.0, 2.0, 3.0}, {}, 2.0);
  ASSERT_EQ(bins.size(), 3u);
  EXPECT_EQ(bins[0].count, 2);
  EXPECT_EQ(bins[0].censored, 1);
  EXPECT_NEAR(bins[0].mean, 1.0, 1e-12);
  EXPECT_NEAR(bins[0].mean_censored_at_stop, (0.9 + 1.1 + 2.0) / 3.0, 1e-12);
  EXPECT_EQ(bins[1].count, 0);
  EXPECT_EQ(bins[1].censored, 2);
  EXPECT_TRUE(std::isnan(bins[1].mean));
  EXPECT_NEAR(bins[1].mean_censored_at_stop, 2.0, 1e-12);
  EXPECT_EQ(bins[2].censored, 0);
  EXPECT_DOUBLE_EQ(bins[2].mean_censored_at_stop, bins[2].mean);
  // Without a stop time the bound is unknown where tracers are censored.
  EXPECT_TRUE(std::isnan(RtProfile(tracers, {0.0, 1.0, 2.0, 3.0}, {})[0].mean_censored_at_stop));
}

// The bootstrap interval of a bin's mean: for n values with sample standard
// deviation s it is close to mean +- 1.96 s / sqrt(n) (normal approximation),
// it brackets the mean, it is the same on every call (fixed seed), and it is
// NaN below two tracers.
TEST(RtProfileTest, BootstrapIntervalMatchesTheNormalApproximation) {
  std::vector<TracerResidence> tracers;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> rt(1.0, 0.1);
  double sum = 0.0, sum2 = 0.0;
  const int n = 200;
  for (int k = 0; k < n; ++k) {
    const double v = rt(rng);
    sum += v;
    sum2 += v * v;
    tracers.push_back(Tracer(k, 0.5, v));
  }
  tracers.push_back(Tracer(n, 1.5, 1.2));  // alone in bin 1
  const std::vector<RtBin> bins = RtProfile(tracers, {0.0, 1.0, 2.0}, {});
  const double mean = sum / n, sd = std::sqrt((sum2 - n * mean * mean) / (n - 1));
  const double half = 1.96 * sd / std::sqrt(double(n));  // 0.0139
  EXPECT_LT(bins[0].ci_lo, bins[0].mean);
  EXPECT_GT(bins[0].ci_hi, bins[0].mean);
  EXPECT_NEAR(bins[0].ci_lo, mean - half, 0.15 * half);
  EXPECT_NEAR(bins[0].ci_hi, mean + half, 0.15 * half);
  const std::vector<RtBin> again = RtProfile(tracers, {0.0, 1.0, 2.0}, {});
  EXPECT_EQ(again[0].ci_lo, bins[0].ci_lo);
  EXPECT_EQ(again[0].ci_hi, bins[0].ci_hi);
  EXPECT_TRUE(std::isnan(bins[1].ci_lo));
  EXPECT_TRUE(std::isnan(bins[1].ci_hi));
}

TEST(RtProfileTest, DefaultLabelsAndNoBins) {
  const std::vector<RtBin> bins = RtProfile({Tracer(1, 0.5, 1.0)}, {0.0, 1.0, 2.0}, {});
  ASSERT_EQ(bins.size(), 2u);
  EXPECT_EQ(bins[0].label, "bin 1");
  EXPECT_EQ(bins[1].label, "bin 2");
  EXPECT_EQ(bins[0].count, 1);
  EXPECT_TRUE(RtProfile({Tracer(1, 0.5, 1.0)}, {0.0}, {}).empty()) << "one edge makes no bin";
  EXPECT_TRUE(RtProfile({Tracer(1, 0.5, 1.0)}, {}, {}).empty());
}

// ---------------------------------------------------------------------------
// FluxCounter

TEST(FluxCounterTest, DownwardCountsPositiveUpwardNegative) {
  FluxCounter flux({0.0, 0.5});
  ASSERT_EQ(flux.planes().size(), 2u);
  // Particle:              A      B      C     D      E     F     G
  const std::vector<double> before = {0.6, 0.1, -0.2, 0.4, 0.5, 0.2, 0.7};
  const std::vector<double> after = {0.4, -0.1, 0.2, 0.6, 0.49, 0.3, -0.1};
  const std::vector<double> vol = {1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0};  // [m^3], distinct bits
  flux.Crossings(before, after, vol);
  // z = 0: B down (+2), C up (-4), G down through both planes (+64).
  EXPECT_DOUBLE_EQ(flux.volume()[0], 2.0 - 4.0 + 64.0);
  // z = 0.5: A down (+1), D up (-8), E from on the plane to below (+16), G (+64).
  EXPECT_DOUBLE_EQ(flux.volume()[1], 1.0 - 8.0 + 16.0 + 64.0);
  // Accumulates; moving back undoes the count.
  flux.Crossings(after, before, vol);
  EXPECT_DOUBLE_EQ(flux.volume()[0], 0.0);
  EXPECT_DOUBLE_EQ(flux.volume()[1], 0.0);
}

}  // namespace
}  // namespace hxdem
