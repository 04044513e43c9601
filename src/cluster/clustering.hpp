#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "map/grid.hpp"

namespace relief {

// The cell offsets (dx, dy) whose centres lie within `radius` metres of a cell's, itself not
// included; with `half`, only those with dy > 0 or dy = 0 < dx (each pair of cells once).
std::vector<Eigen::Vector2i> neighbour_offsets(const Grid& grid, double radius, bool half);

// 2-D Euclidean clustering (paper section 3.3) of the cells where `member` is true: two cells
// join when their centres lie within `radius` metres. Labels are canonical, the smallest cell
// index of the cluster, so any implementation gives the same labels; cells of clusters smaller
// than `min_cells`, and non-members, get -1. Returns the labels of the kept clusters in
// increasing order.
std::vector<std::int32_t> cluster_cells(const Grid& grid, const std::vector<std::uint8_t>& member,
                                        double radius, int min_cells, std::vector<std::int32_t>& label);
// The same, given also the members' indices in increasing order (`member_cells`): the work is
// then in the members, not in every cell of the grid.
std::vector<std::int32_t> cluster_members(const Grid& grid, const std::vector<std::uint8_t>& member,
                                          const std::vector<std::int32_t>& members, double radius, int min_cells,
                                          std::vector<std::int32_t>& label);
// The indices of the cells where `member` is true, in increasing order.
std::vector<std::int32_t> member_cells(const std::vector<std::uint8_t>& member);
// The indices of the cells with a label (>= 0; every other label is -1), in increasing order.
std::vector<std::int32_t> labelled_cells(const std::vector<std::int32_t>& label);

// Whether obstacle cells i and j lie on one surface, a slope and not a step between two objects
// (cluster.step_ratio, src/cluster/height_steps.cpp): the lower stands at least `ratio` times as
// high above its ground as the higher. Always where either height is unknown, or `ratio` is 0.
inline bool one_surface(const std::vector<float>& height, const std::vector<float>& ground, int i, int j,
                        double ratio) {
  const double a = double(height[std::size_t(i)]) - double(ground[std::size_t(i)]);
  const double b = double(height[std::size_t(j)]) - double(ground[std::size_t(j)]);
  if (!std::isfinite(a) || !std::isfinite(b)) return true;
  return std::min(a, b) >= ratio * std::max(a, b);
}

// Union-find whose root is always the smallest index of its component, so that the labels it
// gives are canonical whatever the order of the links: the root of i (halving the path), and the
// link of i's component with j's.
std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t i);
void link_cells(std::vector<std::int32_t>& parent, std::int32_t i, std::int32_t j);
// The labels of the components of `parent` over the cells where `member` is true: a member's
// root where its component has at least `min_cells` cells, else -1 (and -1 for non-members).
// Returns the kept roots in increasing order. `label` may be `parent` itself.
std::vector<std::int32_t> label_components(std::vector<std::int32_t>& parent, const std::vector<std::uint8_t>& member,
                                           int min_cells, std::vector<std::int32_t>& label);
// The same over the `members` (in increasing order) of a grid of `cells` cells; only the members'
// entries of `parent` are read.
std::vector<std::int32_t> label_members(std::vector<std::int32_t>& parent, const std::vector<std::int32_t>& members,
                                        std::size_t cells, int min_cells, std::vector<std::int32_t>& label);

}  // namespace relief
