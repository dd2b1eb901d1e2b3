// The neighbour list's block fronts (engine/src/neighbor_list.h,
// BlockFronts): for each block of owners, the particles its pair stage reaches
// before any earlier block has, which the step prefetches a few blocks ahead.
// A wrong front changes no result (it is a prefetch hint), so these tests
// check the ranges themselves: against hand-made lists with known answers and
// against a brute-force scan of a list BuildPairList made.
#include "engine/src/neighbor_list.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace hxdem::internal {
namespace {

// A list from owner -> partners (each partner > its owner).
PairList ListOf(const std::vector<std::vector<int32_t>>& partners) {
  PairList list;
  list.start.assign(partners.size() + 1, 0);
  for (size_t i = 0; i < partners.size(); ++i) {
    list.start[i + 1] = list.start[i] + static_cast<int32_t>(partners[i].size());
    for (int32_t j : partners[i]) list.j.push_back(j);
  }
  return list;
}

TEST(BlockFrontsTest, NoPairsGivesEachBlockItsOwnParticles) {
  const PairList list = ListOf(std::vector<std::vector<int32_t>>(10));
  std::vector<int32_t> fronts;
  BlockFronts(list, 10, 4, fronts);
  EXPECT_EQ(fronts, (std::vector<int32_t>{0, 4, 8, 10}));
}

TEST(BlockFrontsTest, APartnerAheadMovesTheFrontPastIt) {
  // Blocks of 2 over 8 particles; particle 1 (block 0) pairs with 6 (block 3),
  // particle 2 (block 1) with 3 (its own block).
  const PairList list = ListOf({{}, {6}, {3}, {}, {}, {}, {}, {}});
  std::vector<int32_t> fronts;
  BlockFronts(list, 8, 2, fronts);
  // Block 0 reaches 0..6; blocks 1 and 2 reach nothing new; block 3 reaches 7.
  EXPECT_EQ(fronts, (std::vector<int32_t>{0, 7, 7, 7, 8}));
}

TEST(BlockFrontsTest, EmptyBedHasOneFront) {
  const PairList list = ListOf({});
  std::vector<int32_t> fronts{5, 5};
  BlockFronts(list, 0, 128, fronts);
  EXPECT_EQ(fronts, (std::vector<int32_t>{0}));
}

TEST(BlockFrontsTest, MatchesABruteForceScanOfABuiltList) {
  // 3,000 spheres of radius 5 mm scattered in a 0.3 m x 0.05 m x 0.3 m box,
  // periodic along y, in cell order as a run sorts them.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n0 = 3000;
  std::vector<Vec3> x(n0);
  for (Vec3& p : x) p = Vec3(0.3 * u(rng), 0.05 * u(rng), 0.3 * u(rng));
  const std::vector<double> radius(n0, 0.005);
  PeriodicBox box;
  box.periodic[1] = true;
  box.lo = Vec3(0, 0, 0);
  box.hi = Vec3(0.3, 0.05, 0.3);
  const double skin = 0.001;
  CellGrid grid;
  BuildCellGrid(x, 2 * 0.005 + skin, box, grid);
  std::vector<Vec3> sorted;
  for (int32_t i : CellOrder(grid)) sorted.push_back(x[i]);
  BuildCellGrid(sorted, 2 * 0.005 + skin, box, grid);
  PairList list;
  BuildPairList(sorted, radius, skin, Periodicity(box), grid, /*threads=*/1, list);
  ASSERT_GT(list.size(), 1000u);

  const int64_t block = 128;
  std::vector<int32_t> fronts;
  BlockFronts(list, n0, block, fronts);
  const int64_t blocks = (n0 + block - 1) / block;
  ASSERT_EQ(fronts.size(), static_cast<size_t>(blocks + 1));
  std::vector<bool> touched(n0, false);
  for (int64_t b = 0; b < blocks; ++b) {
    // fronts[b] is one past the largest particle blocks < b touched.
    const auto last = std::find(touched.rbegin(), touched.rend(), true);
    const int64_t expect = last == touched.rend() ? 0 : touched.rend() - last;
    EXPECT_EQ(fronts[b], expect) << "block " << b;
    const int64_t lo = b * block, hi = std::min<int64_t>(n0, lo + block);
    for (int64_t i = lo; i < hi; ++i) {
      touched[i] = true;
      for (int32_t k = list.start[i]; k < list.start[i + 1]; ++k) touched[list.j[k]] = true;
    }
  }
  EXPECT_EQ(fronts[blocks], n0);
  EXPECT_TRUE(std::is_sorted(fronts.begin(), fronts.end()));
  // Partners do reach ahead of their blocks here (else the test shows nothing).
  int64_t ahead = 0;
  for (int64_t b = 0; b < blocks; ++b) ahead += fronts[b + 1] > std::min<int64_t>(n0, (b + 1) * block);
  EXPECT_GT(ahead, blocks / 2);
}

}  // namespace
}  // namespace hxdem::internal
