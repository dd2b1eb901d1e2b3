// Simulation's neighbour lists: the periodic wrap, the cell grid and Verlet
// pair list, the wall candidates, and the contact histories carried across
// builds (by particle id from ContactHistory records at Prepare and
// RestoreState, by index from the replaced lists at every Rebuild).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hxdem/simulation.h"
#include "engine/src/neighbor_list.h"
#include "engine/src/simulation_impl.h"

namespace hxdem {

namespace {

bool HistoryLess(const ContactHistory& x, const ContactHistory& y) {
  return x.a != y.a ? x.a < y.a : x.b < y.b;
}

const ContactHistory* FindHistory(const std::vector<ContactHistory>& h, int64_t a, int64_t b) {
  ContactHistory key;
  key.a = a;
  key.b = b;
  auto it = std::lower_bound(h.begin(), h.end(), key, HistoryLess);
  if (it != h.end() && it->a == a && it->b == b) return &*it;
  return nullptr;
}

}  // namespace

void Simulation::WrapPeriodic() {
  const internal::Periodicity& per = impl_->per;
  const int64_t n = static_cast<int64_t>(particles_.size());
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int64_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      if (!per.on[a]) continue;
      double& c = particles_.x[i][a];
      c -= per.length[a] * std::floor((c - options_.box.lo[a]) * per.inv_length[a]);
    }
  }
}

void Simulation::NewLists() {
  Impl& m = *impl_;
  const int64_t n = static_cast<int64_t>(particles_.size());
  internal::BuildCellGrid(m.x_build, 2.0 * m.rmax + m.skin, options_.box, m.grid);
  internal::BuildPairList(m.x_build, particles_.radius, m.skin, m.per, m.grid, threads_, m.pairs);
  const int64_t np = static_cast<int64_t>(m.pairs.size());
  const bool epsd = options_.contact.rolling_model == RollingModel::kEpsd;
  const ParticleStore& p = particles_;
  m.uniform_material = n > 0 ? p.material[0] : -1;
  for (int64_t i = 1; i < n && m.uniform_material >= 0; ++i) {
    if (p.material[i] != m.uniform_material) m.uniform_material = -1;
  }
  m.same_spheres = n > 0;
  for (int64_t i = 1; i < n && m.same_spheres; ++i) {
    m.same_spheres = p.radius[i] == p.radius[0] && p.inv_mass[i] == p.inv_mass[0];
  }
  if (m.same_spheres) {
    const double r = p.radius[0], im = p.inv_mass[0];
    m.same_r_eff = r * r / (r + r);    // ri * rj / rs (PairForces)
    m.same_m_eff = 1.0 / (im + im);    // 1 / (1/m_i + 1/m_j)
  }
  m.pair_xi.resize(np);
  m.pair_mr.resize(epsd ? np : 0);
  m.LayOutSlots(n, options_.ring_window, threads_, options_);
  if (n >= internal::kPrefetchMinParticles) {
    internal::BlockFronts(m.pairs, n, internal::kStepBlock, m.block_front);
  } else {
    m.block_front.clear();
  }
  m.pair_touching.resize(np);
  m.owner_sum.resize(m.fused ? static_cast<int64_t>(m.range_begin.size() - 1) * internal::kStepBlock : n);
  m.wall_start.assign(n + 1, 0);
  const int64_t slots = static_cast<int64_t>(m.pair_partner.size());
  const int64_t owners = static_cast<int64_t>(m.owner_sum.size());
  // Particle-wall candidates (gap below the skin), each thread a contiguous
  // block of particles into its own buffer; the buffers are concatenated in
  // particle order, so the list does not depend on the thread count.
  const int nthreads = std::max(1, threads_);
  m.wall_part.resize(nthreads);
  for (std::vector<int32_t>& part : m.wall_part) part.clear();  // a smaller team leaves some unused
  const double skin = m.skin;
  const Vec3* const xb = m.x_build.data();
  const double* const radius = p.radius.data();
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const int64_t begin = n * t / nt, end = n * (t + 1) / nt;
    std::vector<int32_t>& mine = m.wall_part[t];
    for (int64_t i = begin; i < end; ++i) {
      const Vec3& x = xb[i];
      const size_t before = mine.size();
      for (size_t w = 0; w < walls_.size(); ++w) {
        const Wall& wall = walls_[w];
        double gap;
        if (wall.kind == WallKind::kPlane) {
          bool inside = true;
          for (int a = 0; a < 3; ++a) {
            inside &= x[a] >= wall.lo[a] - skin && x[a] <= wall.hi[a] + skin;
          }
          if (!inside) continue;
          gap = (x - wall.point).dot(wall.normal) - radius[i];
          if (gap < -2.0 * radius[i]) continue;  // far behind the plane: not this wall's side
        } else {
          const double dx = x[0] - wall.center[0], dz = x[2] - wall.center[2];
          gap = std::sqrt(dx * dx + dz * dz) - wall.radius - radius[i];
        }
        if (gap < skin) mine.push_back(static_cast<int32_t>(w));
      }
      m.wall_start[i + 1] = static_cast<int32_t>(mine.size() - before);
    }
    // This step's results and the histories start at zero (CarryHistory or
    // BuildLists then sets the carried ones); every pair is "touching" until
    // the pair loop has seen it.
#pragma omp for schedule(static)
    for (int64_t k = 0; k < np; ++k) {
      m.pair_xi[k].setZero();
      if (epsd) m.pair_mr[k].setZero();
      m.pair_touching[k] = 1;
    }
#pragma omp for schedule(static)
    for (int64_t q = 0; q < slots; ++q) m.pair_partner[q] = internal::PairSide{};
#pragma omp for schedule(static) nowait
    for (int64_t i = 0; i < owners; ++i) m.owner_sum[i] = internal::PairSide{};
  }
  for (int64_t i = 0; i < n; ++i) m.wall_start[i + 1] += m.wall_start[i];
  m.wall_id.resize(m.wall_start[n]);
  size_t offset = 0;
  for (const std::vector<int32_t>& part : m.wall_part) {
    std::copy(part.begin(), part.end(), m.wall_id.begin() + offset);
    offset += part.size();
  }
  m.wall_xi.assign(m.wall_id.size(), Vec3::Zero());
  m.wall_mr.assign(epsd ? m.wall_id.size() : 0, Vec3::Zero());
  m.wall_point_build.clear();
  for (const Wall& w : walls_) m.wall_point_build.push_back(w.point);
}

// See Impl::ring_size. A pair is near when its partner j is not deferred
// and j - i <= window (SimulationOptions::ring_window): its slot is then
// written (in the owner's block) and read (in the partner's) at most
// ~window particles apart in one range's sweep.
void Simulation::Impl::LayOutSlots(int64_t n, int64_t window, int threads, const SimulationOptions& o) {
  const int64_t np = static_cast<int64_t>(pairs.size());
  const int32_t* const start = pairs.start.data();
  const int32_t* const partner = pairs.j.data();
  const int32_t* const rev_start = pairs.rev_start.data();
  int32_t* const rev_pos = pairs.rev_pos.data();
  const int64_t blocks = (n + internal::kStepBlock - 1) / internal::kStepBlock;
  const int ranges = std::max(1, threads);
  // The ranges: block-aligned, balanced by listed pairs + particles.
  range_begin.assign(ranges + 1, n);
  range_begin[0] = 0;
  if (ranges > 1) {
    const double total = static_cast<double>(np + n);
    int r = 1;
    for (int64_t b = 0; b < blocks && r < ranges; ++b) {
      const int64_t lo = b * internal::kStepBlock;
      while (r < ranges && static_cast<double>(start[lo] + lo) >= total * r / ranges) range_begin[r++] = lo;
    }
  }
  // The deferred particles: partners of an owner in an earlier range (j > i).
  deferred_flag.assign(ranges > 1 ? n : 0, 0);
  deferred = 0;
  for (int r = 0; r + 1 < ranges; ++r) {
    const int64_t next = range_begin[r + 1];
    for (int64_t i = range_begin[r]; i < next; ++i) {
      for (int32_t k = start[i]; k < start[i + 1]; ++k) {
        if (partner[k] >= next) deferred_flag[partner[k]] = 1;
      }
    }
  }
  for (uint8_t d : deferred_flag) deferred += d;
  const bool large = np * static_cast<int64_t>(sizeof(internal::PairSide)) >= o.sweep_min_slot_bytes;
  fused = ranges == 1 || o.threaded_step == ThreadedStep::kSweep ||
          (o.threaded_step == ThreadedStep::kAuto && large &&
           static_cast<double>(deferred) <= o.sweep_max_deferred * static_cast<double>(n));
  block_deferred.clear();
  if (!fused) {
    ring_size = np;
    far_start.clear();
    near_start.clear();
    ring_base.clear(), ring_len.clear(), ring_q0.clear();
    deferred_flag.clear();
    deferred_sum.clear();
    pair_partner.resize(np);
    return;
  }
  const uint8_t* const dflag = deferred_flag.empty() ? nullptr : deferred_flag.data();
  if (deferred > 0) {
    block_deferred.assign(blocks + 1, 0);
    for (int64_t b = 0; b < blocks; ++b) {
      int32_t c = 0;
      for (int64_t i = b * internal::kStepBlock; i < std::min(n, (b + 1) * internal::kStepBlock); ++i) c += dflag[i];
      block_deferred[b + 1] = block_deferred[b] + c;
    }
  }
  deferred_sum.resize(deferred);
  auto far = [&](int64_t i, int32_t j) { return j - i > window || (dflag && dflag[j]); };
  // A partner's far slots first: its owners come in increasing index, and
  // every far owner precedes every near one (a deferred partner has no near
  // ones; otherwise far is i < j - window).
  far_start.assign(n + 1, 0);
  for (int64_t i = 0; i < n; ++i) {
    for (int32_t k = start[i]; k < start[i + 1]; ++k) {
      if (far(i, partner[k])) ++far_start[partner[k] + 1];
    }
  }
  for (int64_t j = 0; j < n; ++j) far_start[j + 1] += far_start[j];
  near_start.resize(n + 1);
  for (int64_t j = 0; j <= n; ++j) near_start[j] = rev_start[j] - far_start[j];
  // Pair k's near index (its partner's near run, in pair order) is
  // rev_pos[k] - far_start[j + 1]; a near pair's owner and partner share a
  // range. While range r's sweep is at block b, the live ones run from the
  // block's first partner slot to the largest index the range's blocks <= b
  // have written: its ring must hold the longest such span.
  ring_base.assign(ranges, 0), ring_len.assign(ranges, 0), ring_q0.assign(ranges, 0);
  ring_size = 0;
  for (int r = 0; r < ranges; ++r) {
    const int64_t r0 = range_begin[r], r1 = range_begin[r + 1];
    int64_t span = 0, top = int64_t{near_start[r0]} - 1;
    for (int64_t lo = r0; lo < r1; lo += internal::kStepBlock) {
      const int64_t hi = std::min(r1, lo + internal::kStepBlock);
      for (int64_t i = lo; i < hi; ++i) {
        for (int32_t k = start[i]; k < start[i + 1]; ++k) {
          const int32_t j = partner[k];
          if (!far(i, j)) top = std::max<int64_t>(top, rev_pos[k] - far_start[j + 1]);
        }
      }
      span = std::max<int64_t>(span, top + 1 - near_start[lo]);
    }
    // Any length no less than the span will do: the live indices then fall
    // on distinct slots (index mod length). No longer than the range's near
    // slots: then each has its own.
    ring_q0[r] = near_start[r0];
    ring_len[r] = std::min<int64_t>(span, near_start[r1] - near_start[r0]);
    ring_base[r] = ring_size;
    ring_size += ring_len[r];
  }
  // The kernel writes pair k's partner side to pair_partner[rev_pos[k]]:
  // its ring slot, or ring_size + its far slot.
  for (int r = 0; r < ranges; ++r) {
    for (int64_t i = range_begin[r]; i < range_begin[r + 1]; ++i) {
      for (int32_t k = start[i]; k < start[i + 1]; ++k) {
        const int32_t j = partner[k];
        rev_pos[k] = !far(i, j) ? static_cast<int32_t>(ring_base[r] + (rev_pos[k] - far_start[j + 1] - ring_q0[r]) %
                                                                         ring_len[r])
                                : static_cast<int32_t>(ring_size + far_start[j] + (rev_pos[k] - rev_start[j]));
      }
    }
  }
  pair_partner.resize(ring_size + far_start[n]);
}

void Simulation::BuildLists(std::vector<ContactHistory> old) {
  Impl& m = *impl_;
  const size_t n = particles_.size();
  NewLists();
  if (old.empty()) return;
  const ParticleStore& p = particles_;
  const bool epsd = options_.contact.rolling_model == RollingModel::kEpsd;
  std::sort(old.begin(), old.end(), HistoryLess);
  // Carry history by ids; orientation is for the smaller id (pairs) or the particle (walls).
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (size_t i = 0; i < n; ++i) {
    for (int32_t k = m.pairs.start[i]; k < m.pairs.start[i + 1]; ++k) {
      const int64_t a = p.id[i], b = p.id[m.pairs.j[k]];
      const ContactHistory* h = a < b ? FindHistory(old, a, b) : FindHistory(old, b, a);
      if (!h) continue;
      const double sign = a < b ? 1.0 : -1.0;
      m.pair_xi[k] = sign * h->tangential;
      if (epsd) m.pair_mr[k] = sign * h->rolling;
    }
    for (int32_t k = m.wall_start[i]; k < m.wall_start[i + 1]; ++k) {
      const ContactHistory* h = FindHistory(old, p.id[i], -int64_t(m.wall_id[k]) - 1);
      if (!h) continue;
      m.wall_xi[k] = h->tangential;
      if (epsd) m.wall_mr[k] = h->rolling;
    }
  }
}

// The values BuildLists(Contacts()) would carry, read from the replaced
// lists (Impl::prev_*) by particle index instead: the old pair of particles
// (i, j) is listed under the one of smaller old index, among its few pairs.
// A history is oriented for its pair's owner: kept when the owner is the
// same particle, negated when the other one owns the pair now. That is
// bitwise what the route through Contacts() gives (there the history is
// multiplied by the same sign +-1 twice, or by opposite ones), and, as
// there, a history that is zero (+-0) leaves the new one at +0.
void Simulation::CarryHistory(const std::vector<int32_t>& order) {
  Impl& m = *impl_;
  const int64_t n = static_cast<int64_t>(particles_.size());
  if (m.prev_start.size() != static_cast<size_t>(n + 1) ||
      m.prev_wall_start.size() != static_cast<size_t>(n + 1)) {
    return;  // no lists before these
  }
  const bool epsd = options_.contact.rolling_model == RollingModel::kEpsd;
  const bool permuted = !order.empty();
  const int32_t* const start = m.pairs.start.data();
  const int32_t* const partner = m.pairs.j.data();
  const int32_t* const prev_start = m.prev_start.data();
  const int32_t* const prev_j = m.prev_j.data();
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int64_t i = 0; i < n; ++i) {
    const int32_t oi = permuted ? order[i] : static_cast<int32_t>(i);
    for (int32_t k = start[i]; k < start[i + 1]; ++k) {
      const int32_t j = partner[k];
      const int32_t oj = permuted ? order[j] : j;
      const bool same = oi < oj;  // the same particle owned the old pair
      const int32_t owner = same ? oi : oj, other = same ? oj : oi;
      for (int32_t q = prev_start[owner]; q < prev_start[owner + 1]; ++q) {
        if (prev_j[q] != other) continue;
        const Vec3& xi = m.prev_xi[q];
        const Vec3 mr = epsd ? m.prev_mr[q] : Vec3::Zero();
        if (!(xi.isZero(0.0) && mr.isZero(0.0))) {
          m.pair_xi[k] = same ? xi : Vec3(-xi);
          if (epsd) m.pair_mr[k] = same ? mr : Vec3(-mr);
        }
        break;
      }
    }
    for (int32_t k = m.wall_start[i]; k < m.wall_start[i + 1]; ++k) {
      for (int32_t q = m.prev_wall_start[oi]; q < m.prev_wall_start[oi + 1]; ++q) {
        if (m.prev_wall_id[q] != m.wall_id[k]) continue;
        const Vec3& xi = m.prev_wall_xi[q];
        const Vec3 mr = epsd ? m.prev_wall_mr[q] : Vec3::Zero();
        if (!(xi.isZero(0.0) && mr.isZero(0.0))) {
          m.wall_xi[k] = xi;
          if (epsd) m.wall_mr[k] = mr;
        }
        break;
      }
    }
  }
}

std::vector<ContactHistory> Simulation::Contacts() const {
  const Impl& m = *impl_;
  std::vector<ContactHistory> out;
  if (!prepared_) return out;
  const ParticleStore& p = particles_;
  const bool epsd = !m.pair_mr.empty();
  const size_t n = std::min(p.size(), m.pairs.start.empty() ? 0 : m.pairs.start.size() - 1);
  for (size_t i = 0; i < n; ++i) {
    for (int32_t k = m.pairs.start[i]; k < m.pairs.start[i + 1]; ++k) {
      const Vec3 mr = epsd ? m.pair_mr[k] : Vec3::Zero();
      if (m.pair_xi[k].isZero(0.0) && mr.isZero(0.0)) continue;
      const int64_t a = p.id[i], b = p.id[m.pairs.j[k]];
      const double sign = a < b ? 1.0 : -1.0;
      out.push_back({std::min(a, b), std::max(a, b), sign * m.pair_xi[k], sign * mr});
    }
    for (int32_t k = m.wall_start[i]; k < m.wall_start[i + 1]; ++k) {
      const Vec3 mr = epsd ? m.wall_mr[k] : Vec3::Zero();
      if (m.wall_xi[k].isZero(0.0) && mr.isZero(0.0)) continue;
      out.push_back({p.id[i], -int64_t(m.wall_id[k]) - 1, m.wall_xi[k], mr});
    }
  }
  return out;
}

bool Simulation::RebuildDue(double max2) const {
  const Impl& m = *impl_;
  double wall_move = 0.0;
  for (size_t w = 0; w < walls_.size(); ++w) {
    wall_move = std::max(wall_move, (walls_[w].point - m.wall_point_build[w]).norm());
  }
  return force_rebuild_ || std::sqrt(max2) + wall_move >= 0.5 * m.skin;
}

void Simulation::Rebuild() {
  Impl& m = *impl_;
  force_rebuild_ = false;
  // The replaced lists move to prev_* (their buffers to be reused next
  // time), where CarryHistory reads the histories from.
  m.pairs.start.swap(m.prev_start);
  m.pairs.j.swap(m.prev_j);
  m.pair_xi.swap(m.prev_xi);
  m.pair_mr.swap(m.prev_mr);
  m.wall_start.swap(m.prev_wall_start);
  m.wall_id.swap(m.prev_wall_id);
  m.wall_xi.swap(m.prev_wall_xi);
  m.wall_mr.swap(m.prev_wall_mr);
  WrapPeriodic();
  ++builds_;
  std::vector<int32_t> order;  // new index -> old index; empty: unchanged
  if (options_.resort_every_rebuilds > 0 && builds_ % options_.resort_every_rebuilds == 0) {
    internal::BuildCellGrid(particles_.x, 2.0 * m.rmax + m.skin, options_.box, m.grid);
    order = internal::CellOrder(m.grid);
    particles_.Permute(order);
    internal::AdviseHugePages(particles_);  // Permute allocated the arrays anew
  }
  m.x_build.assign(particles_.x.begin(), particles_.x.end());
  NewLists();
  CarryHistory(order);
}

}  // namespace hxdem
