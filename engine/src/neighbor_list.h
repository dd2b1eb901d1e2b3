// Cell grid and Verlet pair list (internal).
//
// The grid's cells are at least (largest diameter + skin) wide, so every pair
// closer than r_i + r_j + skin lies in neighbouring cells. The list is a half
// list in CSR form: particle i owns the pairs (i, j) with j > i, ordered by
// neighbour cell then cell content; the order depends only on the positions
// and particle order, never on the thread count. A reverse index numbers, for
// each particle, the pairs it is the second member of (in increasing pair
// order): pair k's partner-side result goes to slot rev_pos[k], and the
// partner's slots are [rev_start[j], rev_start[j+1]). Forces are then
// gathered per particle, in a fixed order, from two contiguous runs, without
// atomics.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hxdem/vec.h"
#include "hxdem/walls.h"
#include "engine/src/huge_pages.h"

namespace hxdem::internal {

// Minimum-image displacement along periodic axes.
struct Periodicity {
  bool on[3] = {false, false, false};
  double length[3] = {0, 0, 0};
  double inv_length[3] = {0, 0, 0};
  explicit Periodicity(const PeriodicBox& box);
  Periodicity() = default;
  // REQUIRES: |d| < 1.5 length along periodic axes (positions are wrapped at
  // every rebuild and move less than the skin between rebuilds). Returns the
  // image applied, as Shift takes it: bit 2a set if length[a] was subtracted
  // along axis a, bit 2a + 1 if it was added; 0 if none.
  int MinimumImage(Vec3& d) const {
    int image = 0;
    for (int a = 0; a < 3; ++a) {
      if (!on[a]) continue;
      if (d[a] > 0.5 * length[a]) {
        d[a] -= length[a];
        image |= 1 << (2 * a);
      } else if (d[a] < -0.5 * length[a]) {
        d[a] += length[a];
        image |= 2 << (2 * a);
      }
    }
    return image;
  }
  // Applies an image MinimumImage returned: the same operations on d.
  void Shift(Vec3& d, int image) const {
    for (int a = 0; a < 3; ++a) {
      if (image & (1 << (2 * a))) {
        d[a] -= length[a];
      } else if (image & (2 << (2 * a))) {
        d[a] += length[a];
      }
    }
  }
};

struct CellGrid {
  Vec3 lo = Vec3::Zero();
  double cell[3] = {1, 1, 1};
  int n[3] = {1, 1, 1};
  std::vector<int32_t> cell_start;  // size ncells + 1
  std::vector<int32_t> items;       // particle indices grouped by cell, increasing within a cell
  int CellOf(const Vec3& x) const;
  int64_t ncells() const { return int64_t(n[0]) * n[1] * n[2]; }
};

// Builds the grid over `x` (bounding box, or the periodic box along periodic axes).
void BuildCellGrid(std::span<const Vec3> x, double min_cell, const PeriodicBox& box,
                   CellGrid& grid);

struct PairList {
  // Huge pages (huge_pages.h) for the per-pair arrays of a large bed.
  HugeVector<int32_t> start;  // size n + 1: pairs of owner i are [start[i], start[i+1])
  HugeVector<int32_t> j;      // partner index (> owner)
  HugeVector<int32_t> rev_start;  // size n + 1: partner slots of particle j are [rev_start[j], rev_start[j+1])
  HugeVector<int32_t> rev_pos;    // size of j: the partner slot of pair k
  // Per pair, the periodic image of x_i - x_j at the build (Periodicity::
  // MinimumImage's code; 0 for most pairs). It stays the minimum image until
  // the next build for every pair that can touch: the pair was within
  // r_i + r_j + skin, each sphere moves less than skin / 2 between builds,
  // and a periodic length is at least twice that cutoff, so the other image
  // stays farther than r_i + r_j. The pair loop applies it (Shift) instead of
  // testing every periodic axis of every pair each step: the same operations
  // on the same values.
  HugeVector<uint8_t> image;
  size_t size() const { return j.size(); }
};

void BuildPairList(std::span<const Vec3> x, std::span<const double> radius, double skin,
                   const Periodicity& per, const CellGrid& grid, int threads, PairList& list);

// The first particle index each block of `block` owners reaches first in a
// sweep over the blocks in order: fronts[b] is one past the largest index
// that blocks 0 .. b-1 touch (their own particles and their partners), so
// [fronts[b], fronts[b + 1]) are the particles that block b touches before any
// earlier block has. Size blocks + 1; fronts[0] = 0, fronts[blocks] = n when
// n > 0. Non-decreasing.
//
// Why: in the particle order a block's partners lie up to a layer of cells
// ahead of it (partners are j > i), and a particle's x, v and w were last
// touched a whole step earlier; on a bed larger than the cache they come
// from memory at the moment the block's pair stage first reads them. The step
// prefetches each block's front range a few blocks ahead (Simulation::
// PairForces); bench/README.md measures it.
void BlockFronts(const PairList& list, int64_t n, int64_t block, std::vector<int32_t>& fronts);

// Permutation that orders particles by cell (spatial locality).
std::vector<int32_t> CellOrder(const CellGrid& grid);

}  // namespace hxdem::internal
