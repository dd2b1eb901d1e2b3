// Particle storage: structure of arrays.
//
// Hot data (touched every step by the integrator and the contact loop) are
// separate contiguous arrays: position, velocity, angular velocity, force,
// torque, radius, inverse mass and inverse moment of inertia (8 arrays,
// 5 x 24 B + 3 x 8 B = 144 B per particle). Cold bookkeeping (stable id,
// material, tags, mass) sits in its own arrays and is read only by analyses.
//
// Indices are not stable: the simulation re-sorts particles in space for cache
// locality. Use `id` to follow a particle over time.
#pragma once

#include <cstdint>
#include <vector>

#include "hxdem/vec.h"

namespace hxdem {

// Tag bits a particle may carry.
enum ParticleTag : uint32_t {
  kTagNone = 0,
  kTagTracer = 1u << 0,  // member of the tracer layer
  kTagTracked = 1u << 1, // trajectory recorded
  kTagLeft = 1u << 2,    // has crossed the outlet
};

struct ParticleStore {
  // Hot, per step.
  std::vector<Vec3> x;      // position [m]
  std::vector<Vec3> v;      // velocity [m/s]
  std::vector<Vec3> w;      // angular velocity [rad/s]
  std::vector<Vec3> f;      // force [N] (contacts only; gravity added in the integrator)
  std::vector<Vec3> t;      // torque [N m]
  std::vector<double> radius;     // [m]
  std::vector<double> inv_mass;   // [1/kg]
  std::vector<double> inv_inertia;  // [1/(kg m^2)], solid sphere I = 2/5 m r^2
  // Cold.
  std::vector<int64_t> id;       // stable identifier, unique
  std::vector<int32_t> material; // index into the MaterialTable
  std::vector<uint32_t> tags;    // ParticleTag bits

  size_t size() const { return x.size(); }
  double mass(size_t i) const { return 1.0 / inv_mass[i]; }

  // Appends a sphere at rest. Mass and inertia follow from radius and density.
  void Add(int64_t pid, const Vec3& pos, double r, double density, int32_t mat);
  void Clear();
  // Reorders every array by `order` (new index k holds old index order[k]).
  void Permute(const std::vector<int32_t>& order);
};

}  // namespace hxdem
