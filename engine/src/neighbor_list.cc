#include "engine/src/neighbor_list.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hxdem::internal {

Periodicity::Periodicity(const PeriodicBox& box) {
  for (int a = 0; a < 3; ++a) {
    on[a] = box.periodic[a];
    length[a] = box.hi[a] - box.lo[a];
    inv_length[a] = on[a] ? 1.0 / length[a] : 0.0;
  }
}

int CellGrid::CellOf(const Vec3& x) const {
  int c[3];
  for (int a = 0; a < 3; ++a) {
    int k = static_cast<int>(std::floor((x[a] - lo[a]) / cell[a]));
    c[a] = std::clamp(k, 0, n[a] - 1);
  }
  return (c[2] * n[1] + c[1]) * n[0] + c[0];
}

void BuildCellGrid(std::span<const Vec3> x, double min_cell, const PeriodicBox& box,
                   CellGrid& grid) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max());
  Vec3 hi = Vec3::Constant(std::numeric_limits<double>::lowest());
  for (const Vec3& p : x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (x.empty()) lo = hi = Vec3::Zero();
  for (int a = 0; a < 3; ++a) {
    if (box.periodic[a]) {
      lo[a] = box.lo[a];
      hi[a] = box.hi[a];
    }
    const double extent = std::max(hi[a] - lo[a], min_cell);
    // Bound the grid so a runaway particle cannot allocate the world.
    const double nc = std::min(std::floor(extent / min_cell), 4096.0);
    grid.n[a] = std::max(1, static_cast<int>(nc));
    grid.cell[a] = extent / grid.n[a];
    grid.lo[a] = lo[a];
  }
  const int64_t nc = grid.ncells();
  grid.cell_start.assign(nc + 1, 0);
  std::vector<int32_t> cell_of(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    cell_of[i] = grid.CellOf(x[i]);
    ++grid.cell_start[cell_of[i] + 1];
  }
  for (int64_t c = 0; c < nc; ++c) grid.cell_start[c + 1] += grid.cell_start[c];
  grid.items.resize(x.size());
  std::vector<int32_t> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
  for (size_t i = 0; i < x.size(); ++i) grid.items[fill[cell_of[i]]++] = static_cast<int32_t>(i);
}

namespace {

// The distinct neighbour cells of cell (cx, cy, cz), including itself, in a
// fixed order. Along periodic axes offsets wrap; when an axis has fewer than 3
// cells the wrapped offsets coincide and are listed once.
int NeighbourCells(const CellGrid& g, const Periodicity& per, int cx, int cy, int cz,
                   int32_t* out) {
  int count = 0;
  int ax[3][3] = {}, an[3] = {};
  const int c[3] = {cx, cy, cz};
  for (int a = 0; a < 3; ++a) {
    an[a] = 0;
    for (int o = -1; o <= 1; ++o) {
      int k = c[a] + o;
      if (per.on[a]) {
        k = (k % g.n[a] + g.n[a]) % g.n[a];
      } else if (k < 0 || k >= g.n[a]) {
        continue;
      }
      bool seen = false;
      for (int q = 0; q < an[a]; ++q) seen |= (ax[a][q] == k);
      if (!seen) ax[a][an[a]++] = k;
    }
  }
  for (int z = 0; z < an[2]; ++z)
    for (int y = 0; y < an[1]; ++y)
      for (int xk = 0; xk < an[0]; ++xk)
        out[count++] = (ax[2][z] * g.n[1] + ax[1][y]) * g.n[0] + ax[0][xk];
  return count;
}

}  // namespace

void BuildPairList(std::span<const Vec3> x, std::span<const double> radius, double skin,
                   const Periodicity& per, const CellGrid& grid, int threads, PairList& list) {
  const int n = static_cast<int>(x.size());
  list.start.assign(n + 1, 0);
  // Each thread handles a contiguous block of owners and keeps its entries;
  // blocks are concatenated in owner order, so the list is thread-count independent.
  const int nthreads = std::max(1, threads);
  std::vector<std::vector<int32_t>> partial(nthreads);
  std::vector<std::vector<uint8_t>> partial_image(nthreads);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const int begin = static_cast<int>(int64_t(n) * t / nt);
    const int end = static_cast<int>(int64_t(n) * (t + 1) / nt);
    std::vector<int32_t>& mine = partial[t];
    std::vector<uint8_t>& mine_image = partial_image[t];
    // Written through local pointers, grown before each owner to hold all of
    // its candidates: no push_back (its capacity check reloads the vector
    // after every byte store, which may alias it), no reload of x's or
    // radius's data either.
    mine.resize(4096);
    mine_image.resize(4096);
    size_t count = 0;
    int32_t cells[27];
    const int32_t* const items = grid.items.data();
    const int32_t* const cell_start = grid.cell_start.data();
    const Vec3* const xp = x.data();
    const double* const rp = radius.data();
    int32_t* const start = list.start.data();
    for (int i = begin; i < end; ++i) {
      const Vec3 xi = xp[i];
      const double ri = rp[i];
      const int ci = grid.CellOf(xi);
      const int cx = ci % grid.n[0];
      const int cy = (ci / grid.n[0]) % grid.n[1];
      const int cz = ci / (grid.n[0] * grid.n[1]);
      const int nc = NeighbourCells(grid, per, cx, cy, cz, cells);
      size_t candidates = 0;
      for (int q = 0; q < nc; ++q) candidates += cell_start[cells[q] + 1] - cell_start[cells[q]];
      if (count + candidates > mine.size()) {
        mine.resize(2 * (count + candidates));
        mine_image.resize(2 * (count + candidates));
      }
      int32_t* const jp = mine.data();
      uint8_t* const ip = mine_image.data();
      size_t c = count;
      for (int q = 0; q < nc; ++q) {
        // A cell lists its particles in increasing index order (BuildCellGrid
        // fills it so): the partners j > i are the run after upper_bound.
        const int32_t* const cell_end = items + cell_start[cells[q] + 1];
        for (const int32_t* s = std::upper_bound(items + cell_start[cells[q]], cell_end, i);
             s < cell_end; ++s) {
          const int32_t j = *s;
          Vec3 d = xi - xp[j];
          const int image = per.MinimumImage(d);
          const double cut = ri + rp[j] + skin;
          if (d.squaredNorm() < cut * cut) {
            jp[c] = j;
            ip[c] = static_cast<uint8_t>(image);
            ++c;
          }
        }
      }
      start[i + 1] = static_cast<int32_t>(c - count);
      count = c;
    }
    mine.resize(count);
    mine_image.resize(count);
  }
  for (int i = 0; i < n; ++i) list.start[i + 1] += list.start[i];
  list.j.resize(list.start[n]);
  list.image.resize(list.start[n]);
  size_t offset = 0;
  for (int t = 0; t < nthreads; ++t) {
    std::copy(partial[t].begin(), partial[t].end(), list.j.begin() + offset);
    std::copy(partial_image[t].begin(), partial_image[t].end(), list.image.begin() + offset);
    offset += partial[t].size();
  }
  // Reverse index, in increasing pair order for each partner.
  list.rev_start.assign(n + 1, 0);
  for (int32_t j : list.j) ++list.rev_start[j + 1];
  for (int i = 0; i < n; ++i) list.rev_start[i + 1] += list.rev_start[i];
  list.rev_pos.resize(list.j.size());
  std::vector<int32_t> fill(list.rev_start.begin(), list.rev_start.end() - 1);
  for (size_t k = 0; k < list.j.size(); ++k) list.rev_pos[k] = fill[list.j[k]]++;
}

void BlockFronts(const PairList& list, int64_t n, int64_t block, std::vector<int32_t>& fronts) {
  const int64_t blocks = (n + block - 1) / block;
  fronts.assign(blocks + 1, 0);
  int64_t top = -1;  // the largest index touched so far
  for (int64_t b = 0; b < blocks; ++b) {
    fronts[b] = static_cast<int32_t>(top + 1);
    const int64_t lo = b * block, hi = std::min(n, lo + block);
    top = std::max(top, hi - 1);
    for (int32_t k = list.start[lo]; k < list.start[hi]; ++k) top = std::max<int64_t>(top, list.j[k]);
  }
  fronts[blocks] = static_cast<int32_t>(top + 1);
}

std::vector<int32_t> CellOrder(const CellGrid& grid) {
  return grid.items;  // grouped by cell, in index order within a cell
}

}  // namespace hxdem::internal
