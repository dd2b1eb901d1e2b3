// The state and measurements of a Simulation: kinetic energy, speeds,
// counters and memory, and saving and restoring its whole state (bitwise
// continuation). The step itself is in simulation.cc.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/src/huge_pages.h"
#include "engine/src/neighbor_list.h"
#include "engine/src/simulation_impl.h"
#include "hxdem/simulation.h"

namespace hxdem {
namespace {

// Fixed-order parallel sum: blocks of 4096 summed in parallel, then serially.
template <typename F>
double DeterministicSum(size_t n, int threads, F term) {
  constexpr size_t kSumBlock = 4096;
  const size_t nb = (n + kSumBlock - 1) / kSumBlock;
  std::vector<double> part(nb, 0.0);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (size_t b = 0; b < nb; ++b) {
    double s = 0.0;
    const size_t end = std::min(n, (b + 1) * kSumBlock);
    for (size_t i = b * kSumBlock; i < end; ++i) s += term(i);
    part[b] = s;
  }
  double total = 0.0;
  for (double s : part) total += s;
  return total;
}

}  // namespace
}  // namespace hxdem

namespace hxdem {

double Simulation::KineticEnergy() const {
  const ParticleStore& p = particles_;
  return DeterministicSum(p.size(), threads_, [&p](size_t i) {
    return 0.5 * (p.v[i].squaredNorm() / p.inv_mass[i] + p.w[i].squaredNorm() / p.inv_inertia[i]);
  });
}

Vec3 Simulation::HalfStepSpin(size_t i) const {
  const ParticleStore& p = particles_;
  return p.w[i] + p.t[i] * (p.inv_inertia[i] * (0.5 * dt_));  // as IntegrateFirstHalf
}

double Simulation::MaxSpeed() const {
  const ParticleStore& p = particles_;
  double m2 = 0.0;
  const int64_t n = static_cast<int64_t>(p.size());
#pragma omp parallel for schedule(static) reduction(max : m2) num_threads(threads_)
  for (int64_t i = 0; i < n; ++i) m2 = std::max(m2, p.v[i].squaredNorm());
  return std::sqrt(m2);
}

SimulationStats Simulation::stats() const {
  const Impl& m = *impl_;
  SimulationStats s;
  s.steps = step_;
  s.neighbour_builds = builds_;
  s.pair_entries = static_cast<int64_t>(m.pairs.size());
  s.pair_kernel_lanes = m.kernel_width;
  int64_t active = 0;  // the pairs the last pair stage found overlapping
  for (uint8_t t : m.pair_touching) active += t;
  s.active_contacts = active;
  s.step_path = m.fused ? ThreadedStep::kSweep : ThreadedStep::kTwoPhase;
  s.deferred = m.deferred;
  s.ring_slots = m.ring_size;
  s.far_slots = static_cast<int64_t>(m.pair_partner.size()) - m.ring_size;
  const size_t n = particles_.size();
  const size_t np = m.pairs.size();
  const size_t nw = m.wall_id.size();
  s.bytes = n * (5 * sizeof(Vec3) + 3 * sizeof(double) + sizeof(int64_t) + 2 * sizeof(int32_t)) +
            n * sizeof(Vec3) /* x_build */ + 4 * (n + 1) * sizeof(int32_t) /* CSR starts */ +
            m.owner_sum.size() * sizeof(internal::PairSide) +
            np * (2 * sizeof(int32_t) + sizeof(Vec3) + 2 * sizeof(uint8_t)) +
            m.pair_partner.size() * sizeof(internal::PairSide) +
            (m.far_start.size() + m.near_start.size()) * sizeof(int32_t) +
            m.deferred_flag.size() * sizeof(uint8_t) +
            (m.block_deferred.size() + m.block_front.size()) * sizeof(int32_t) +
            m.deferred_sum.size() * sizeof(internal::PairSide) +
            m.pair_mr.size() * sizeof(Vec3) +
            nw * (sizeof(int32_t) + sizeof(Vec3)) + m.wall_mr.size() * sizeof(Vec3) +
            (m.grid.cell_start.size() + m.grid.items.size()) * sizeof(int32_t) +
            // the replaced lists Rebuild carries the histories from
            (m.prev_start.size() + m.prev_j.size() + m.prev_wall_start.size() + m.prev_wall_id.size()) *
                sizeof(int32_t) +
            (m.prev_xi.size() + m.prev_mr.size() + m.prev_wall_xi.size() + m.prev_wall_mr.size()) * sizeof(Vec3);
  return s;
}

SimulationState Simulation::SaveState(uint64_t rng_state) const {
  SimulationState s;
  s.particles = particles_;
  s.x_at_build.assign(impl_->x_build.begin(), impl_->x_build.end());
  s.wall_points_at_build = impl_->wall_point_build;
  s.contacts = Contacts();
  for (const Wall& w : walls_) {
    s.wall_points.push_back(w.point);
    s.wall_velocities.push_back(w.velocity);
  }
  s.time = time_;
  s.step = step_;
  s.builds = builds_;
  s.rng_state = rng_state;
  return s;
}

Status Simulation::RestoreState(const SimulationState& s) {
  if (!prepared_) return Status::FailedPrecondition("RestoreState: call Prepare() first");
  if (s.wall_points.size() != walls_.size() || s.wall_velocities.size() != walls_.size()) {
    return Status::InvalidArgument("RestoreState: the state has " + std::to_string(s.wall_points.size()) +
                                   " walls, this simulation " + std::to_string(walls_.size()) +
                                   ": restore into a simulation built from the same case");
  }
  if (s.x_at_build.size() != s.particles.size() || s.wall_points_at_build.size() != walls_.size()) {
    return Status::InvalidArgument("RestoreState: x_at_build and particles differ in size");
  }
  particles_ = s.particles;
  internal::AdviseHugePages(particles_);
  impl_->x_build.assign(s.x_at_build.begin(), s.x_at_build.end());
  time_ = s.time;
  step_ = s.step;
  builds_ = s.builds;
  // Rebuild the lists exactly as they were: from the particle and wall
  // positions of the last build, so the lists, and with them the order of
  // every force sum and the next rebuild, match the uninterrupted run.
  for (size_t w = 0; w < walls_.size(); ++w) walls_[w].point = s.wall_points_at_build[w];
  BuildLists(s.contacts);
  for (size_t w = 0; w < walls_.size(); ++w) {
    walls_[w].point = s.wall_points[w];
    walls_[w].velocity = s.wall_velocities[w];
  }
  return Status::Ok();
}

}  // namespace hxdem
