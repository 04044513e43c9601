#pragma once
// Boxes the scanner intersects analytically, without Embree: hedges, movers and the ego body.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "sim/polygon.hpp"

namespace relief::sim {

struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: the box's unit axes
  Eigen::Vector3d half = Eigen::Vector3d::Zero();      // half extents along those axes
};

// Where a ray runs through a box: it enters at `enter` (through the face whose outward normal
// is `normal`) and leaves at `exit`, distances in units of the direction's length.
struct BoxCrossing {
  double enter = 0, exit = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// The part of origin + t * direction with t in [t_min, t_max] inside the box (slab test);
// nullopt when the ray misses it there. A ray that starts inside enters at t_min, and its normal
// is then the one facing against the direction on the nearest face it would have entered by.
std::optional<BoxCrossing> cross_box(const OrientedBox& box, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction, double t_min,
                                     double t_max);

bool contains(const OrientedBox& box, const Eigen::Vector3d& point);

// A vertical box over a footprint rectangle, from z_bottom to z_top.
OrientedBox upright_box(const Rectangle& footprint, double z_bottom, double z_top);

OrientedBox from_aligned(const Eigen::AlignedBox3d& box);

}  // namespace relief::sim
