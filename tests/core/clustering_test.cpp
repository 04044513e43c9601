#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "cluster/clustering.hpp"

using namespace relief;

TEST(Clustering, MatchesAFloodFillReferenceWithCanonicalLabels) {
  Grid grid{60, 0.1, {-30, -30}};
  std::mt19937 rng(5);
  std::bernoulli_distribution occupied(0.3);
  for (double radius : {0.1, 0.15, 0.25}) {
    std::vector<std::uint8_t> member(60 * 60);
    for (auto& m : member) m = occupied(rng);
    std::vector<std::int32_t> label;
    const auto roots = cluster_cells(grid, member, radius, 1, label);
    // Reference: flood fill from each unvisited member in index order; its label is the first
    // (smallest) index reached.
    std::vector<std::int32_t> ref(member.size(), -1);
    const int reach = int(radius / 0.1 + 1e-9);
    for (int start = 0; start < int(member.size()); ++start) {
      if (!member[start] || ref[start] >= 0) continue;
      std::vector<int> stack{start};
      ref[start] = start;
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dx = -reach; dx <= reach; ++dx) {
            if ((dx * dx + dy * dy) * 0.01 > radius * radius + 1e-9) continue;
            const int jx = i % 60 + dx, jy = i / 60 + dy;
            if (!grid.contains(jx, jy)) continue;
            const int j = grid.index(jx, jy);
            if (member[j] && ref[j] < 0) {
              ref[j] = start;
              stack.push_back(j);
            }
          }
      }
    }
    EXPECT_EQ(label, ref) << "radius " << radius;
    for (std::int32_t r : roots) EXPECT_EQ(label[r], r);
  }
}

TEST(Clustering, SmallClustersAreDropped) {
  Grid grid{10, 0.1, {0, 0}};
  std::vector<std::uint8_t> member(100, 0);
  member[11] = member[12] = 1;               // two cells
  member[55] = member[56] = member[65] = 1;  // three cells
  std::vector<std::int32_t> label;
  const auto roots = cluster_cells(grid, member, 0.1, 3, label);
  ASSERT_EQ(roots.size(), 1u);
  EXPECT_EQ(roots[0], 55);
  EXPECT_EQ(label[11], -1);
  EXPECT_EQ(label[65], 55);
}
