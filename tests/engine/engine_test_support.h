// Shared set-up for the engine verification tests: the paper's materials with
// chosen pair properties, particle lookup by id, and small analytic helpers.
//
// Everything here is header-only and test-only. Units are SI throughout.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "hxdem/material.h"
#include "hxdem/particles.h"
#include "hxdem/simulation.h"
#include "hxdem/vec.h"

namespace hxdem::test {

// The paper's particle (Table 1): semi-coke, d = 40 mm.
inline constexpr double kRadius = 0.02;          // [m]
inline constexpr double kCokeDensity = 1000.0;   // [kg/m^3]
inline constexpr int kCoke = 0;                  // material index in PaperDefaults()
inline constexpr int kSteel = 1;
inline constexpr double kG = 9.81;               // [m/s^2]

// Effective moduli of the paper's material pairs (EDEM/LIGGGHTS forms, see
// material.h), computed by hand from G = 1e8 Pa / 7e10 Pa, nu = 0.3.
inline constexpr double kEStarPP = 1.42857e8;    // [Pa]
inline constexpr double kGStarPP = 2.94118e7;    // [Pa]
inline constexpr double kEStarPW = 2.85307e8;    // [Pa]
inline constexpr double kGStarPW = 5.87396e7;    // [Pa]
inline constexpr double kRayleighPaper = 2.1468e-4;  // [s], R = 20 mm semi-coke

// Paper materials with the particle-particle and particle-wall pair
// properties replaced (e.g. friction off for pure normal impacts).
inline MaterialTable PaperMaterials(const PairProperties& pp, const PairProperties& pw) {
  MaterialTable t = MaterialTable::PaperDefaults();
  t.SetPair(kCoke, kCoke, pp);
  t.SetPair(kCoke, kSteel, pw);
  return t;
}

inline double SphereMass(double radius, double density) {
  return density * 4.0 / 3.0 * M_PI * radius * radius * radius;
}

// Index of the particle with stable id `pid` (indices change on re-sorts).
// Returns -1 if absent.
inline int64_t IndexOf(const ParticleStore& p, int64_t pid) {
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] == pid) return static_cast<int64_t>(i);
  }
  return -1;
}

// Hertz static overlap of a sphere of mass m pressed by its weight m g onto
// a flat (R* = R): F = 4/3 E* sqrt(R) delta^{3/2} = m g (Hertz 1882; Johnson,
// Contact Mechanics, eq. 4.22).
inline double HertzStaticOverlap(double m, double g, double e_star, double r) {
  return std::pow(3.0 * m * g / (4.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
}

// A measured value for RecordProperty (shown in --gtest_output=xml), 6 digits.
inline std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Options with no gravity and a small time-step fraction, for impacts.
inline SimulationOptions ImpactOptions(double dt_fraction) {
  SimulationOptions o;
  o.gravity = Vec3::Zero();
  o.dt_fraction = dt_fraction;
  o.threads = 1;
  o.contact.rolling_model = RollingModel::kNone;
  return o;
}

// Bitwise comparison of the dynamic state, forces and torques included (and
// of the particle order, which the spatial re-sort changes): what the
// determinism and thread-count tests assert.
inline void ExpectBitwiseEqual(const ParticleStore& a, const ParticleStore& b) {
  ASSERT_EQ(a.size(), b.size());
  const size_t n = a.size();
  EXPECT_EQ(0, std::memcmp(a.id.data(), b.id.data(), n * sizeof(int64_t))) << "particle order differs";
  EXPECT_EQ(0, std::memcmp(a.x.data(), b.x.data(), n * sizeof(Vec3))) << "positions differ";
  EXPECT_EQ(0, std::memcmp(a.v.data(), b.v.data(), n * sizeof(Vec3))) << "velocities differ";
  EXPECT_EQ(0, std::memcmp(a.w.data(), b.w.data(), n * sizeof(Vec3))) << "spins differ";
  EXPECT_EQ(0, std::memcmp(a.f.data(), b.f.data(), n * sizeof(Vec3))) << "forces differ";
  EXPECT_EQ(0, std::memcmp(a.t.data(), b.t.data(), n * sizeof(Vec3))) << "torques differ";
}

}  // namespace hxdem::test
