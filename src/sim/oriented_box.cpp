// Ray against oriented box: the slab test in the box's own frame.
#include "sim/oriented_box.hpp"

#include <cmath>
#include <limits>

namespace relief::sim {

std::optional<BoxCrossing> cross_box(const OrientedBox& box, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction, double t_min,
                                     double t_max) {
  // Most rays pass far from a given box: its bounding sphere turns them away cheaply.
  const Eigen::Vector3d to_center = box.center - origin;
  const double r2 = box.half.squaredNorm(), v2 = to_center.squaredNorm();
  const double along = to_center.dot(direction), d2 = direction.squaredNorm();
  if (v2 > r2 && (along < 0 || v2 - along * along / d2 > r2)) return std::nullopt;
  const Eigen::Vector3d o = box.axes.transpose() * (origin - box.center);
  const Eigen::Vector3d d = box.axes.transpose() * direction;
  double enter = -std::numeric_limits<double>::infinity();
  double exit = std::numeric_limits<double>::infinity();
  int enter_axis = 2;
  double enter_sign = 1;
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0) {  // parallel to the slab: inside it or never
      if (std::abs(o[axis]) > box.half[axis]) return std::nullopt;
      continue;
    }
    double t1 = (-box.half[axis] - o[axis]) / d[axis];
    double t2 = (box.half[axis] - o[axis]) / d[axis];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > enter) {
      enter = t1;
      enter_axis = axis;
      enter_sign = d[axis] > 0 ? -1 : 1;  // the face the ray comes in through
    }
    exit = std::min(exit, t2);
  }
  enter = std::max(enter, t_min);
  exit = std::min(exit, t_max);
  if (!(enter <= exit)) return std::nullopt;
  BoxCrossing crossing;
  crossing.enter = enter;
  crossing.exit = exit;
  crossing.normal = enter_sign * box.axes.col(enter_axis);
  return crossing;
}

bool contains(const OrientedBox& box, const Eigen::Vector3d& point) {
  const Eigen::Vector3d p = box.axes.transpose() * (point - box.center);
  return (p.cwiseAbs().array() <= box.half.array()).all();
}

OrientedBox upright_box(const Rectangle& footprint, double z_bottom, double z_top) {
  OrientedBox box;
  box.center << footprint.center, 0.5 * (z_bottom + z_top);
  const double c = std::cos(footprint.yaw), s = std::sin(footprint.yaw);
  box.axes << c, -s, 0, s, c, 0, 0, 0, 1;
  box.half << 0.5 * footprint.length, 0.5 * footprint.width, 0.5 * (z_top - z_bottom);
  return box;
}

OrientedBox from_aligned(const Eigen::AlignedBox3d& aligned) {
  OrientedBox box;
  box.center = aligned.center();
  box.half = 0.5 * (aligned.max() - aligned.min());
  return box;
}

}  // namespace relief::sim
