#include "hxdem/simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/src/contact_hertz_mindlin.h"
#include "engine/src/neighbor_list.h"
#include "engine/src/pair_kernel.h"
#include "engine/src/rolling_friction.h"
#include "engine/src/simulation_impl.h"
#include "engine/src/wall_contacts.h"
#include "engine/src/work_team.h"

namespace hxdem {

using internal::ContactCoeffs;

namespace {

constexpr int kMax = MaterialTable::kMax;

// The two variants whose torque acts along the sphere's own spin: the
// per-contact magnitudes are summed in the gather (PairSide::roll).
bool SphereSpinTorque(RollingModel m) {
  return m == RollingModel::kConstantTorque || m == RollingModel::kConstantTorqueLiteral;
}

using internal::kStepBlock;

// Prefetches the cache lines of rows [from, to) of `rows` into every cache
// level (a hint: no effect on results).
void PrefetchRows(const Vec3* rows, int64_t from, int64_t to) {
  const uintptr_t end = reinterpret_cast<uintptr_t>(rows + to);
  for (uintptr_t a = reinterpret_cast<uintptr_t>(rows + from) & ~uintptr_t{63}; a < end; a += 64) {
    __builtin_prefetch(reinterpret_cast<const void*>(a), /*rw=*/0, /*locality=*/3);
  }
}

// The arrays of the gather stage, as plain local pointers: the compiler then
// reloads no vector's data pointer after a store to a particle array.
struct GatherView {
  const internal::PairSide* owner_sum = nullptr;  // its first entry is particle owner_begin's
  int64_t owner_begin = 0;
  internal::PairSide* pair_partner = nullptr;
  const int32_t* rev_start = nullptr;   // two-phase layout
  const int32_t* far_start = nullptr;   // the sweep's (Impl::ring_size)
  const int32_t* near_start = nullptr;
  const internal::PairSide* far = nullptr;  // pair_partner + Impl::ring_size
  internal::PairSide* ring = nullptr;  // this range's ring; its slots are zeroed as they are read
  int64_t ring_size = 0;               // its length
  int64_t ring_q0 = 0;                 // the near index of its first slot's first use
  const int32_t* wall_start = nullptr;
  const Vec3* x_build = nullptr;
  Vec3* x = nullptr;
  Vec3* v = nullptr;
  Vec3* w = nullptr;
  Vec3* force = nullptr;
  Vec3* torque = nullptr;
  const double* radius = nullptr;
  const double* inv_mass = nullptr;
  const double* inv_inertia = nullptr;
  Vec3 gravity = Vec3::Zero();
  double dt = 0.0;
  bool stick = false;  // kConstantTorque (else the literal variant), when kSpinRoll
  internal::WallContactView walls;
};

// Stage 4 (+5, +1 of the next step) on particles [begin, end): see
// Simulation::GatherAndWallForces. kSpinRoll: a constant-torque rolling
// variant (the per-contact magnitudes are summed and applied along the
// sphere's own spin here). Every sum and kick has the operations, in the
// order, of the stage-by-stage loops: the results are bitwise theirs. kRing:
// the fused sweep's slot layout (Impl::ring_size), else one slot a pair in
// rev_start order.
template <bool kKick, bool kDrift, bool kSpinRoll, bool kRing>
double GatherRange(const GatherView& g, int64_t begin, int64_t end) {
  static_assert(kKick || !kDrift, "the drift follows the kick");
  const double dt = g.dt, half_dt = 0.5 * g.dt;
  const Vec3 gravity = g.gravity;
  double max2 = 0.0;
  // Locals, not g's fields: g's address escapes (to AddWallContacts), so a
  // store to a particle array could change them as far as the compiler knows.
  const internal::PairSide* const owner_sum = g.owner_sum;
  const int64_t owner_begin = g.owner_begin;
  internal::PairSide* const pair_partner = g.pair_partner;
  const int32_t* const rev_start = g.rev_start;
  const int32_t* const wall_start = g.wall_start;
  const Vec3* const x_build = g.x_build;
  Vec3* const x = g.x;
  Vec3* const v = g.v;
  Vec3* const w = g.w;
  const double* const inv_mass = g.inv_mass;
  const double* const inv_inertia = g.inv_inertia;
  // Each particle's partner slots and wall candidates follow the previous
  // particle's (CSR): one running position each, not two index loads a particle.
  const int32_t* const far_start = g.far_start;
  const int32_t* const near_start = g.near_start;
  const int64_t ring_size = g.ring_size;
  const internal::PairSide* const far = g.far;
  internal::PairSide* const ring = g.ring;
  const internal::PairSide* o = kRing ? far + far_start[begin] : pair_partner + rev_start[begin];
  int32_t q_near = kRing ? near_start[begin] : 0;
  int64_t slot = kRing && ring_size > 0 ? (q_near - g.ring_q0) % ring_size : 0;  // q_near's ring slot
  int32_t k_begin = wall_start[begin];
  for (int64_t i = begin; i < end; ++i) {
    const internal::PairSide& own = owner_sum[i - owner_begin];  // the owned pairs, summed in pair order
    // Scalar sums (kept in registers; the same operations as Vec3's).
    double fx = own.force[0], fy = own.force[1], fz = own.force[2];
    double tx = own.torque[0], ty = own.torque[1], tz = own.torque[2];
    double roll = kSpinRoll ? own.roll : 0.0;  // constant-torque rolling resistance available [N m]
    // The partner slots, in pair order (with kRing: the far ones, then the near ones).
    const internal::PairSide* const o_end = kRing ? far + far_start[i + 1] : pair_partner + rev_start[i + 1];
    for (const internal::PairSide* q = o; q != o_end; ++q) {
      fx -= q->force[0], fy -= q->force[1], fz -= q->force[2];
      tx += q->torque[0], ty += q->torque[1], tz += q->torque[2];
      if constexpr (kSpinRoll) roll += q->roll;
    }
    o = o_end;  // (not the loop's own pointer: GCC would recompute its end value by a division)
    if constexpr (kRing) {
      const int32_t q_end = near_start[i + 1];
      for (; q_near != q_end; ++q_near) {
        internal::PairSide& q = ring[slot];
        if (++slot == ring_size) slot = 0;
        fx -= q.force[0], fy -= q.force[1], fz -= q.force[2];
        tx += q.torque[0], ty += q.torque[1], tz += q.torque[2];
        if constexpr (kSpinRoll) roll += q.roll;
        q = internal::PairSide{};  // free for the slot's next pair
      }
    }
    Vec3 f(fx, fy, fz), t(tx, ty, tz);
    const int32_t k_end = wall_start[i + 1];
    if (k_begin != k_end) {
      // Through a copy: f, t and roll stay in registers for the particles
      // without wall candidates, the most.
      internal::WallSums sums{f, t, roll};
      internal::AddWallContacts(g.walls, i, x[i], g.radius[i], k_begin, k_end, sums);
      f = sums.force, t = sums.torque, roll = sums.roll;
      k_begin = k_end;
    }
    if constexpr (kSpinRoll) {
      if (roll > 0.0) {
        t += g.stick ? internal::ConstantTorque(roll, t, w[i], inv_inertia[i], dt)
                     : internal::LiteralConstantTorque(roll, w[i]);
      }
    }
    if constexpr (!kDrift) {
      // The forces of the last step, as Step() leaves them. With the drift
      // the next gather overwrites them before anything reads them (the
      // next stage 1 is this one, and a rebuild between resumes at stage 3).
      g.force[i] = f;
      g.torque[i] = t;
    }
    if constexpr (kKick) {  // stage 5, fused: the second half kick needs only this particle's force
      // v += (f / m + g) dt/2 and w += t / I dt/2, the half kick's increments
      // computed once and added once per half kick (as two loops would).
      const Vec3 dv = (f * inv_mass[i] + gravity) * half_dt;
      const Vec3 dw = t * (inv_inertia[i] * half_dt);
      Vec3 vi = v[i] + dv;
      Vec3 wi = w[i] + dw;
      if constexpr (kDrift) {  // the next step's first half (as IntegrateFirstHalf)
        vi += dv;
        wi += dw;
        const Vec3 xi = x[i] + vi * dt;
        x[i] = xi;
        max2 = std::max(max2, (xi - x_build[i]).squaredNorm());
      }
      v[i] = vi;
      w[i] = wi;
    }
  }
  return max2;
}

// One loop per combination, so none of these tests is made per particle.
// (A drift without a kick is never asked for: see the header.)
template <bool kRing>
double GatherFor(const GatherView& g, int64_t begin, int64_t end, bool kick, bool drift, bool spin_roll) {
  if (spin_roll) {
    if (drift) return GatherRange<true, true, true, kRing>(g, begin, end);
    return kick ? GatherRange<true, false, true, kRing>(g, begin, end)
                : GatherRange<false, false, true, kRing>(g, begin, end);
  }
  if (drift) return GatherRange<true, true, false, kRing>(g, begin, end);
  return kick ? GatherRange<true, false, false, kRing>(g, begin, end)
              : GatherRange<false, false, false, kRing>(g, begin, end);
}

}  // namespace

Simulation::Simulation(MaterialTable materials, SimulationOptions options)
    : materials_(std::move(materials)), options_(std::move(options)), impl_(new Impl) {}

Simulation::~Simulation() = default;

Status Simulation::Prepare() {
  if (Status s = materials_.Validate(); !s.ok()) return s;
  const size_t n = particles_.size();
  {
    const int max_threads = options_.threads > 0 ? options_.threads : omp_get_num_procs();
    const int per = std::max(1, options_.min_particles_per_thread);
    threads_ = std::clamp(static_cast<int>(n / per), 1, std::max(1, max_threads));
    impl_->barrier = std::make_unique<internal::TeamBarrier>(threads_);
    impl_->queue = std::make_unique<internal::BlockQueue>(threads_);
    impl_->per_thread.assign(threads_, Impl::PerThread{});
    // The vectorised kernel covers every rolling model but EPSD (per-pair
    // torque history), which runs on the scalar path.
    const bool vector_model = options_.contact.rolling_model != RollingModel::kEpsd;
    impl_->kernel_width = options_.scalar_pair_kernel || !vector_model ? 0 : internal::PairKernelWidth();
  }
  for (size_t i = 0; i < n; ++i) {
    if (particles_.material[i] < 0 || particles_.material[i] >= materials_.size()) {
      return Status::InvalidArgument("particle " + std::to_string(particles_.id[i]) +
                                     ": material index out of range");
    }
    if (!(particles_.radius[i] > 0)) {
      return Status::InvalidArgument("particle " + std::to_string(particles_.id[i]) +
                                     ": radius must be > 0 m");
    }
  }
  for (size_t w = 0; w < walls_.size(); ++w) {
    if (walls_[w].material < 0 || walls_[w].material >= materials_.size()) {
      return Status::InvalidArgument("walls[" + std::to_string(w) + "] (" + walls_[w].name +
                                     "): material index out of range");
    }
  }
  // Pair coefficients for every material pair.
  impl_->coeffs.assign(kMax * kMax, ContactCoeffs{});
  for (int a = 0; a < materials_.size(); ++a) {
    for (int b = 0; b < materials_.size(); ++b) {
      PairCoefficients pc =
          ComputePairCoefficients(materials_.material(a), materials_.material(b), materials_.pair(a, b));
      impl_->coeffs[a * kMax + b] = {pc.e_star, pc.g_star, -2.0 * std::sqrt(5.0 / 6.0) * pc.beta,
                                     pc.friction, pc.rolling};
    }
  }
  // Time step: the smallest Rayleigh time over particles.
  double rmin = std::numeric_limits<double>::max(), rmax = 0.0;
  rayleigh_ = std::numeric_limits<double>::max();
  for (size_t i = 0; i < n; ++i) {
    rmin = std::min(rmin, particles_.radius[i]);
    rmax = std::max(rmax, particles_.radius[i]);
    rayleigh_ = std::min(rayleigh_, RayleighTime(materials_.material(particles_.material[i]),
                                                 particles_.radius[i]));
  }
  if (n == 0) {
    rmin = rmax = 0.0;
    rayleigh_ = 0.0;
  }
  if (options_.dt > 0.0) {
    dt_ = options_.dt;
    if (n > 0 && dt_ > rayleigh_ && !options_.force_dt) {
      return Status::InvalidArgument(
          "dt = " + std::to_string(dt_) + " s exceeds the Rayleigh time " + std::to_string(rayleigh_) +
          " s of the smallest particle: the explicit scheme would be unstable. Use a smaller dt (or "
          "dt_fraction, default 0.2 of the Rayleigh time), or set force_dt to accept it");
    }
  } else {
    if (!(options_.dt_fraction > 0.0 && options_.dt_fraction <= 1.0) && !options_.force_dt) {
      return Status::InvalidArgument("dt_fraction must lie in (0, 1] of the Rayleigh time");
    }
    if (n == 0) return Status::FailedPrecondition("no particles: add particles before Prepare()");
    dt_ = options_.dt_fraction * rayleigh_;
  }
  impl_->rmax = rmax;
  impl_->skin = options_.skin > 0.0 ? options_.skin : 0.2 * rmin;
  impl_->per = internal::Periodicity(options_.box);
  for (int a = 0; a < 3; ++a) {
    if (!options_.box.periodic[a]) continue;
    const double len = options_.box.hi[a] - options_.box.lo[a];
    const double need = 2.0 * (2.0 * rmax + impl_->skin);
    if (!(len >= need)) {
      return Status::InvalidArgument(
          "periodic length along axis " + std::to_string(a) + " is " + std::to_string(len) +
          " m; it must be at least 2 x (largest diameter + skin) = " + std::to_string(need) +
          " m so that a particle meets each neighbour once: enlarge the periodic box");
    }
  }
  // Prepare may be called again after a change of particles or walls: keep
  // the histories of contacts that still exist.
  std::vector<ContactHistory> history = Contacts();
  WrapPeriodic();
  prepared_ = true;
  internal::AdviseHugePages(particles_);  // the caller filled them: collapse a large bed's into 2 MB pages
  impl_->x_build.assign(particles_.x.begin(), particles_.x.end());
  BuildLists(std::move(history));
  AllForces();
  return Status::Ok();
}

// Design note. Velocity Verlet in stages (simulation.h), one parallel region
// per Step() call (more only when a list rebuild interrupts it: a rebuild
// runs between regions, and may change the path, chosen at every build by
// Impl::LayOutSlots). Two paths, bitwise the same results; one thread always
// sweeps.
//
// The two-phase step (StepTwoPhase; several threads, by default), two
// synchronisation points per step:
//   A(s)  per particle: gather the forces of step s-1 (pair buffers + walls),
//         its second half kick, then step s's first half kick and drift
//   sync  (serial: walls move, the displacement check decides a rebuild)
//   B(s)  pair forces of step s into the per-pair buffers
//   sync  (serial: time advances)
// A fuses what was two loops: particle i's second half kick of step s-1 and
// first half kick of step s need only its own force, so the same floating
// point operations happen in the same order as with separate stages (results
// are bitwise those of the unfused loop). The first A of a call has no
// pending gather (the forces are complete when Step returns); the last step
// ends with a gather and second half kick. Work is shared in blocks of
// kStepBlock particles, taken dynamically (work_team.h): a thread preempted
// by another program holds back at most one block.
//
// The sweep (StepSweep; one thread, or one range a thread where
// SimulationOptions::threaded_step asks for it):
// one sweep a step, so each block's data is touched once a step while it is
// in the cache. Range r's thread takes its blocks in order, and for each
// block b runs
//   B(s, b)  the pair forces of the pairs its particles own, then
//   A(s, b)  its particles' gather of step s, second half kick, and step
//            s+1's first half kick and drift (the last step of the call: no
//            drift, f and t stored), except for the deferred particles,
// then, once a step, the one synchronisation point, whose serial part runs
// the deferred particles' A(s) (GatherDeferred), moves the walls and makes
// the displacement check (a rebuild, if due, before the next sweep). Legal
// because the half list pairs i only with j > i: B(s, b) reads the
// positions and velocities of its owners and of partners in blocks >= b of
// its range, none drifted yet, and of deferred partners in later ranges
// (drifted only after every sweep); every pair whose partner lies in block
// b and is not deferred is owned in a block <= b of the same range, so its
// result is in its slot before A(s, b) reads it. A deferred particle's
// slots are its own (not in a ring) and its owner sums are kept
// (Impl::deferred_sum) until its gather. Each particle's sums take the same
// values in the same order as in the two-phase loop: the results are
// bitwise those of any thread count and either path. The owner sums of a
// block go to its range's kStepBlock scratch (Impl::owner_sum), which
// A(s, b) reads straight back. Ranges are static: a thread preempted by
// another program holds back the whole step (bench/README.md measures it).
void Simulation::Step(int64_t nsteps) {
  int64_t s = 0;          // steps of this call whose forces are complete
  bool drifted = false;   // step s's first half is done (its forces are not)
  while (s < nsteps) {
    if (impl_->fused) {
      StepSweep(nsteps, s, drifted);
    } else {
      StepTwoPhase(nsteps, s, drifted);
    }
  }
}

void Simulation::StepTwoPhase(int64_t nsteps, int64_t& s, bool& drifted) {
  Impl& m = *impl_;
  const int64_t n = static_cast<int64_t>(particles_.size());
  const int64_t blocks = (n + kStepBlock - 1) / kStepBlock;
  const int team = threads_;
  const int64_t s0 = s;
  const bool resume = drifted;  // after a rebuild: step s's pair forces are next
  bool rebuild = false;
  int64_t reached = s;
  m.queue->Reset(blocks);
#pragma omp parallel num_threads(team) if (team > 1)
  {
#pragma omp single
    m.barrier->SetThreads(omp_get_num_threads());  // the team OpenMP gave (its end synchronises)
    const int t = omp_get_thread_num();
    Impl::PerThread& mine = m.per_thread[t];
    int64_t ls = s0;
    bool skip_first_half = resume;
    for (;;) {
      if (!skip_first_half) {
        // A(ls): the previous step's gather + second half kick (pending
        // unless this is the call's first step), then this step's first half.
        const bool gather = ls > s0;
        mine.max2 = 0.0;
        m.queue->Run(t, [&](int64_t b) {
          const int64_t lo = b * kStepBlock, hi = std::min(n, lo + kStepBlock);
          const double d2 = gather ? GatherAndWallForces(lo, hi, /*kick=*/true, /*drift=*/true)
                                   : IntegrateFirstHalf(lo, hi);
          mine.max2 = std::max(mine.max2, d2);
        });
        m.barrier->Wait([&] {
          double max2 = 0.0;
          for (const Impl::PerThread& q : m.per_thread) max2 = std::max(max2, q.max2);
          MoveWalls();
          rebuild = RebuildDue(max2);
          m.queue->Reset(blocks);
        });
        if (rebuild) break;  // every thread sees the same decision; rebuilt after the region
      }
      skip_first_half = false;
      // B(ls): pair forces.
      m.queue->Run(t, [&](int64_t b) {
        const int64_t lo = b * kStepBlock, hi = std::min(n, lo + kStepBlock);
        PairForces(lo, hi, t);
      });
      ++ls;
      m.barrier->Wait([&] {
        time_ += dt_;
        ++step_;
        m.queue->Reset(blocks);
      });
      if (ls == nsteps) {
        // The last step's gather and second half kick.
        m.queue->Run(t, [&](int64_t b) {
          const int64_t lo = b * kStepBlock, hi = std::min(n, lo + kStepBlock);
          GatherAndWallForces(lo, hi, /*kick=*/true, /*drift=*/false);
        });
        break;
      }
    }
    if (t == 0) reached = ls;
  }  // the region's end joins the team
  s = reached;
  drifted = rebuild;
  if (rebuild) Rebuild();
}

void Simulation::StepSweep(int64_t nsteps, int64_t& s, bool& drifted) {
  Impl& m = *impl_;
  const int ranges = static_cast<int>(m.range_begin.size()) - 1;
  const int64_t s0 = s;
  const bool resume = drifted;  // after a rebuild: step s's sweep is next
  bool rebuild = false;
  int64_t reached = s;
#pragma omp parallel num_threads(ranges) if (ranges > 1)
  {
#pragma omp single
    m.barrier->SetThreads(omp_get_num_threads());  // the team OpenMP gave (its end synchronises)
    const int t = omp_get_thread_num(), team = omp_get_num_threads();
    Impl::PerThread& mine = m.per_thread[t];
    int64_t ls = s0;
    if (!resume) {
      // The call's first half (the forces are complete when Step returns).
      mine.max2 = 0.0;
      for (int r = t; r < ranges; r += team) {
        for (int64_t lo = m.range_begin[r]; lo < m.range_begin[r + 1]; lo += kStepBlock) {
          mine.max2 = std::max(mine.max2, IntegrateFirstHalf(lo, std::min(m.range_begin[r + 1], lo + kStepBlock)));
        }
      }
      m.barrier->Wait([&] {
        double max2 = 0.0;
        for (int q = 0; q < team; ++q) max2 = std::max(max2, m.per_thread[q].max2);
        MoveWalls();
        rebuild = RebuildDue(max2);
      });
    }
    while (!rebuild) {  // every thread sees the same decision; rebuilt after the region
      const bool last = ls + 1 == nsteps;
      mine.max2 = 0.0;
      for (int r = t; r < ranges; r += team) {
        mine.max2 = std::max(mine.max2, SweepRange(r, t, /*kick=*/true, /*drift=*/!last));
      }
      ++ls;
      m.barrier->Wait([&] {
        double max2 = GatherDeferred(/*kick=*/true, /*drift=*/!last);
        for (int q = 0; q < team; ++q) max2 = std::max(max2, m.per_thread[q].max2);
        time_ += dt_;
        ++step_;
        if (!last) {
          MoveWalls();
          rebuild = RebuildDue(max2);
        }
      });
      if (last) break;
    }
    if (t == 0) reached = ls;
  }  // the region's end joins the team
  s = reached;
  drifted = rebuild;
  if (rebuild) Rebuild();
}

double Simulation::SweepRange(int r, int thread, bool kick, bool drift) {
  Impl& m = *impl_;
  const int64_t end = m.range_begin[r + 1];
  const internal::PairSide* const scratch = m.owner_sum.data() + r * kStepBlock;
  double max2 = 0.0;
  for (int64_t lo = m.range_begin[r]; lo < end; lo += kStepBlock) {
    const int64_t hi = std::min(end, lo + kStepBlock);
    PairForces(lo, hi, thread, r);
    const int64_t b = lo / kStepBlock;  // the ranges are block-aligned
    if (m.block_deferred.empty() || m.block_deferred[b] == m.block_deferred[b + 1]) {
      max2 = std::max(max2, GatherAndWallForces(lo, hi, kick, drift, r));
      continue;
    }
    // The runs of particles that are not deferred; the deferred ones' owner
    // sums kept for GatherDeferred.
    int32_t rank = m.block_deferred[b];
    int64_t run = lo;
    for (int64_t i = lo; i < hi; ++i) {
      if (!m.deferred_flag[i]) continue;
      if (run < i) max2 = std::max(max2, GatherAndWallForces(run, i, kick, drift, r));
      m.deferred_sum[rank++] = scratch[i - lo];
      run = i + 1;
    }
    if (run < hi) max2 = std::max(max2, GatherAndWallForces(run, hi, kick, drift, r));
  }
  return max2;
}

double Simulation::GatherDeferred(bool kick, bool drift) {
  Impl& m = *impl_;
  const int64_t n = static_cast<int64_t>(particles_.size());
  double max2 = 0.0;
  const int64_t blocks = static_cast<int64_t>(m.block_deferred.size()) - 1;
  for (int64_t b = 0; b < blocks; ++b) {
    if (m.block_deferred[b] == m.block_deferred[b + 1]) continue;
    const int64_t hi = std::min(n, (b + 1) * kStepBlock);
    int32_t rank = m.block_deferred[b];
    for (int64_t i = b * kStepBlock; i < hi;) {
      if (!m.deferred_flag[i]) {
        ++i;
        continue;
      }
      int64_t run_end = i + 1;
      while (run_end < hi && m.deferred_flag[run_end]) ++run_end;
      max2 = std::max(max2, GatherAndWallForces(i, run_end, kick, drift, 0, rank));
      rank += static_cast<int32_t>(run_end - i);
      i = run_end;
    }
  }
  return max2;
}

double Simulation::IntegrateFirstHalf(int64_t begin, int64_t end) {
  ParticleStore& p = particles_;
  // Plain local pointers, as in the gather (a study steps in chunks of about
  // ten steps, and each chunk starts here: through the vectors this loop was
  // 7 of the paper case's instructions a particle-step).
  const Vec3* const x_build = impl_->x_build.data();
  Vec3* const x = p.x.data();
  Vec3* const v = p.v.data();
  Vec3* const w = p.w.data();
  const Vec3* const f = p.f.data();
  const Vec3* const t = p.t.data();
  const double* const inv_mass = p.inv_mass.data();
  const double* const inv_inertia = p.inv_inertia.data();
  const double h = 0.5 * dt_, dt = dt_;
  const Vec3 g = options_.gravity;
  double max2 = 0.0;  // largest squared displacement since the last build (one pass, not two)
  for (int64_t i = begin; i < end; ++i) {
    const Vec3 vi = v[i] + (f[i] * inv_mass[i] + g) * h;
    w[i] += t[i] * (inv_inertia[i] * h);
    const Vec3 xi = x[i] + vi * dt;
    v[i] = vi;
    x[i] = xi;
    max2 = std::max(max2, (xi - x_build[i]).squaredNorm());
  }
  return max2;
}

void Simulation::MoveWalls() {
  for (Wall& w : walls_) {
    if (w.kind == WallKind::kPlane) w.point += w.velocity * dt_;
  }
}

void Simulation::AllForces() {
  const int64_t n = static_cast<int64_t>(particles_.size());
  const int64_t blocks = (n + kStepBlock - 1) / kStepBlock;
  if (impl_->fused) {  // StepSweep's sweep without the kicks (its owner sums are a block's scratch)
    const int ranges = static_cast<int>(impl_->range_begin.size()) - 1;
#pragma omp parallel num_threads(ranges) if (ranges > 1)
    for (int r = omp_get_thread_num(); r < ranges; r += omp_get_num_threads()) {
      SweepRange(r, omp_get_thread_num(), /*kick=*/false, /*drift=*/false);
    }
    GatherDeferred(/*kick=*/false, /*drift=*/false);
    return;
  }
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int64_t b = 0; b < blocks; ++b) {
    PairForces(b * kStepBlock, std::min(n, (b + 1) * kStepBlock), omp_get_thread_num());
  }
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int64_t b = 0; b < blocks; ++b) {
    GatherAndWallForces(b * kStepBlock, std::min(n, (b + 1) * kStepBlock), /*kick=*/false, /*drift=*/false);
  }
}

void Simulation::PairForcesBatched(int64_t begin, int64_t end, int thread, int r) {
  Impl& m = *impl_;
  const ParticleStore& p = particles_;
  internal::PairBatch& b = m.per_thread[thread].batch;
  // The stager and the kernel see the Vec3 and PairSide arrays as doubles.
  static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(internal::PairSide) == 7 * sizeof(double));
  // Plain local pointers: a store through one of them then makes the
  // compiler reload nothing.
  const int32_t* const material = p.material.data();
  const int32_t* const rev_pos = m.pairs.rev_pos.data();
  Vec3* const pair_xi = m.pair_xi.data();
  // The sweep: range r's block scratch.
  internal::PairSide* const owner_sum = m.owner_sum.data() + (m.fused ? r * kStepBlock : 0);
  internal::PairSide* const pair_partner = m.pair_partner.data();
  const ContactCoeffs* const coeffs = m.coeffs.data();
  b.uniform = m.uniform_material >= 0;
  b.same_spheres = m.same_spheres;
  b.same_r_eff = m.same_r_eff;
  b.same_m_eff = m.same_m_eff;
  if (b.uniform) {
    const ContactCoeffs& cc = coeffs[m.uniform_material * kMax + m.uniform_material];
    b.e_star[0] = cc.e_star, b.g_star[0] = cc.g_star, b.damp[0] = cc.damp;
    b.friction[0] = cc.friction, b.rolling[0] = cc.rolling;
  }
  b.v = reinterpret_cast<const double*>(p.v.data());
  b.w = reinterpret_cast<const double*>(p.w.data());
  b.inv_mass = p.inv_mass.data();
  b.pair_xi = reinterpret_cast<double*>(pair_xi);
  b.row_particles = static_cast<int64_t>(p.size()) - 1;
  b.row_pairs = static_cast<int64_t>(m.pairs.size()) - 1;
  b.rev_pos = rev_pos;
  const int64_t owner_begin = m.fused ? begin : 0;
  b.owner_sum = reinterpret_cast<double*>(owner_sum);
  b.owner_begin = owner_begin;
  b.pair_partner = reinterpret_cast<double*>(pair_partner);
  b.ctorque = SphereSpinTorque(options_.contact.rolling_model);
  const bool clipped = options_.contact.restitution_mode == RestitutionMode::kClipped;
  const bool cdt = options_.contact.rolling_model == RollingModel::kCdt;
  for (int64_t i = begin; i < end; ++i) owner_sum[i - owner_begin] = internal::PairSide{};
  // Compute the staged pairs; the kernel writes their results back.
  auto flush = [&](int64_t c) {
    b.size = c;
    if (!b.uniform) {
      for (int64_t q = 0; q < c; ++q) {
        const ContactCoeffs& cc = coeffs[material[b.owner[q]] * kMax + material[b.partner[q]]];
        b.e_star[q] = cc.e_star, b.g_star[q] = cc.g_star, b.damp[q] = cc.damp;
        b.friction[q] = cc.friction, b.rolling[q] = cc.rolling;
      }
    }
    internal::PairKernel(b, clipped, cdt, dt_, m.kernel_width);
  };
  using Flush = decltype(flush);
  internal::PairStageView stage{};
  stage.x = reinterpret_cast<const double*>(p.x.data());
  stage.radius = p.radius.data();
  stage.start = m.pairs.start.data();
  stage.partner = m.pairs.j.data();
  stage.rev_pos = rev_pos;
  stage.image = m.pairs.image.data();
  stage.pairs = static_cast<int64_t>(m.pairs.size());
  stage.particles = static_cast<int64_t>(p.size());
  stage.same_radius = m.same_spheres;
  for (int a = 0; a < 3; ++a) stage.length[a] = m.per.length[a];
  stage.touching = m.pair_touching.data();
  stage.pair_xi = reinterpret_cast<double*>(pair_xi);
  stage.pair_partner = reinterpret_cast<double*>(pair_partner);
  internal::StagePairs(
      stage, b, begin, end, [](void* context, int64_t c) { (*static_cast<Flush*>(context))(c); }, &flush);
}

void Simulation::PairForces(int64_t begin, int64_t end, int thread, int r) {
  Impl& m = *impl_;
  // Ask for the particles that the pair stage kPrefetchBlocks blocks on
  // reaches first (Impl::block_front): on a bed larger than the cache their
  // x, v and w come from memory, and the hardware prefetcher does not see
  // that front (it runs up to a layer of cells ahead of the owners). A hint
  // only: the same results whether or not it lands.
  if (const size_t ahead = static_cast<size_t>(begin / kStepBlock + internal::kPrefetchBlocks);
      ahead + 1 < m.block_front.size()) {
    const ParticleStore& p = particles_;
    const int64_t from = m.block_front[ahead], to = m.block_front[ahead + 1];
    PrefetchRows(p.x.data(), from, to);
    PrefetchRows(p.v.data(), from, to);
    PrefetchRows(p.w.data(), from, to);
  }
  if (m.kernel_width > 0) {
    PairForcesBatched(begin, end, thread, r);
    return;
  }
  internal::PairSide* const owner_sum = m.owner_sum.data() + (m.fused ? r * kStepBlock : 0);
  const int64_t owner_begin = m.fused ? begin : 0;
  ParticleStore& p = particles_;
  const double dt = dt_;
  const ContactOptions& co = options_.contact;
  const bool epsd = co.rolling_model == RollingModel::kEpsd;
  const bool ctorque = SphereSpinTorque(co.rolling_model);
  const bool cdt = co.rolling_model == RollingModel::kCdt;

  // Stage: pair forces, one slot per listed pair.
  for (int64_t i = begin; i < end; ++i) {
    const Vec3 xi = p.x[i];
    const double ri = p.radius[i];
    const int mi = p.material[i];
    internal::PairSide own;  // the owner's side, summed in pair order
    for (int32_t k = m.pairs.start[i]; k < m.pairs.start[i + 1]; ++k) {
      const int32_t j = m.pairs.j[k];
      Vec3 d = xi - p.x[j];
      if (m.pairs.image[k]) m.per.Shift(d, m.pairs.image[k]);
      const double r2 = d.squaredNorm();
      const double rs = ri + p.radius[j];
      if (r2 >= rs * rs) {
        if (m.pair_touching[k]) {
          m.pair_xi[k].setZero();
          if (epsd) m.pair_mr[k].setZero();
          m.pair_partner[m.pairs.rev_pos[k]] = internal::PairSide{};
          m.pair_touching[k] = 0;
        }
        continue;
      }
      m.pair_touching[k] = 1;
      const double dist = std::sqrt(r2);
      const Vec3 nrm = d / dist;
      const double delta = rs - dist;
      const double ci = ri - 0.5 * delta, cj = p.radius[j] - 0.5 * delta;
      const Vec3 vrel = p.v[i] - p.v[j] - ci * p.w[i].cross(nrm) - cj * p.w[j].cross(nrm);
      const double r_eff = ri * p.radius[j] / rs;
      const double m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
      const ContactCoeffs& c = m.coeffs[mi * kMax + p.material[j]];
      const internal::NormalTangentialForce nt = internal::HertzMindlin(
          nrm, delta, vrel, r_eff, m_eff, c, co.restitution_mode, dt, m.pair_xi[k]);
      const Vec3 ft = nt.force - nt.fn * nrm;
      const Vec3 nxft = nrm.cross(ft);
      Vec3 ti = -ci * nxft, tj = -cj * nxft;
      const double fabs_n = std::abs(nt.fn);
      double roll_i = 0.0, roll_j = 0.0;
      if (ctorque) {
        roll_i = c.rolling * fabs_n * ci;
        roll_j = c.rolling * fabs_n * cj;
      } else if (epsd) {
        const double ii = 1.0 / p.inv_inertia[i] + ci * ci / p.inv_mass[i];
        const double ij = 1.0 / p.inv_inertia[j] + cj * cj / p.inv_mass[j];
        const Vec3 mr = internal::Epsd(c.rolling, fabs_n, nt.sn, r_eff, 1.0 / (1.0 / ii + 1.0 / ij),
                                       co.epsd_damping_ratio, nrm, p.w[i] - p.w[j], dt, m.pair_mr[k]);
        ti += mr;
        tj -= mr;
      } else if (cdt) {
        const Vec3 tr = internal::Cdt(c.rolling, (2.0 / 3.0) * nt.sn * delta, r_eff, nrm, p.w[i] - p.w[j]);
        ti -= tr;
        tj += tr;
      }
      own.force += nt.force;
      own.torque += ti;
      if (ctorque) own.roll += roll_i;
      m.pair_partner[m.pairs.rev_pos[k]] = {nt.force, tj, roll_j};
    }
    owner_sum[i - owner_begin] = own;
  }

}

double Simulation::GatherAndWallForces(int64_t begin, int64_t end, bool kick, bool drift, int r, int64_t deferred) {
  Impl& m = *impl_;
  ParticleStore& p = particles_;
  const RollingModel rm = options_.contact.rolling_model;
  GatherView g;
  if (deferred >= 0) {  // the deferred owner sums, from entry `deferred` on
    g.owner_sum = m.deferred_sum.data() + deferred;
    g.owner_begin = begin;
  } else if (m.fused) {  // range r's block scratch (the ranges are block-aligned)
    g.owner_sum = m.owner_sum.data() + r * kStepBlock;
    g.owner_begin = begin - begin % kStepBlock;
  } else {
    g.owner_sum = m.owner_sum.data();
    g.owner_begin = 0;
  }
  g.pair_partner = m.pair_partner.data();
  g.rev_start = m.pairs.rev_start.data();
  g.far_start = m.far_start.data();
  g.near_start = m.near_start.data();
  if (m.fused) {
    g.far = m.pair_partner.data() + m.ring_size;
    g.ring = m.pair_partner.data() + m.ring_base[r];
    g.ring_size = m.ring_len[r];
    g.ring_q0 = m.ring_q0[r];
  }
  g.wall_start = m.wall_start.data();
  g.x_build = m.x_build.data();
  g.x = p.x.data();
  g.v = p.v.data();
  g.w = p.w.data();
  g.force = p.f.data();
  g.torque = p.t.data();
  g.radius = p.radius.data();
  g.inv_mass = p.inv_mass.data();
  g.inv_inertia = p.inv_inertia.data();
  g.gravity = options_.gravity;
  g.dt = dt_;
  g.stick = rm == RollingModel::kConstantTorque;
  g.walls.walls = walls_.data();
  g.walls.wall_id = m.wall_id.data();
  g.walls.wall_xi = m.wall_xi.data();
  g.walls.wall_mr = m.wall_mr.empty() ? nullptr : m.wall_mr.data();
  g.walls.coeffs = m.coeffs.data();
  g.walls.coeff_stride = kMax;
  g.walls.contact = &options_.contact;
  g.walls.dt = dt_;
  g.walls.v = p.v.data();
  g.walls.w = p.w.data();
  g.walls.inv_mass = p.inv_mass.data();
  g.walls.inv_inertia = p.inv_inertia.data();
  g.walls.material = p.material.data();
  if (m.fused) return GatherFor<true>(g, begin, end, kick, drift, SphereSpinTorque(rm));
  return GatherFor<false>(g, begin, end, kick, drift, SphereSpinTorque(rm));
}

}  // namespace hxdem
