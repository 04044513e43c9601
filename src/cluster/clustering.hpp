#pragma once
#include <cstdint>
#include <vector>

#include "map/grid.hpp"

namespace relief {

// 2-D Euclidean clustering (paper section 3.3) of the cells where `member` is true: two cells
// join when their centres lie within `radius` metres. Labels are canonical, the smallest cell
// index of the cluster, so any implementation gives the same labels; cells of clusters smaller
// than `min_cells`, and non-members, get -1. Returns the labels of the kept clusters in
// increasing order.
std::vector<std::int32_t> cluster_cells(const Grid& grid, const std::vector<std::uint8_t>& member,
                                        double radius, int min_cells, std::vector<std::int32_t>& label);

}  // namespace relief
