#pragma once
// The convex hull of a few dozen 3-D points, for the irregular rocks of the scenes.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

namespace relief::sim {

// Triangles of the hull as indices into `points`, counter-clockwise seen from outside. Points
// inside the hull are left out. Incremental, O(n^2): meant for tens of points in general
// position (random points are). Throws relief::Error when all points lie in one plane.
std::vector<std::array<int, 3>> convex_hull_3d(const std::vector<Eigen::Vector3d>& points);

}  // namespace relief::sim
