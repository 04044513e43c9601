#pragma once
// What the scene builders share (scene.cpp, street_objects.cpp, movers.cpp): checks that name
// the field, mesh pieces, and truth boxes in relief's convention.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "relief/error.hpp"
#include "relief/sim/scene.hpp"
#include "sim/polygon.hpp"

namespace relief::sim {

inline void scene_require(bool ok, const std::string& what) {
  if (!ok) throw Error("Scene: " + what);
}

inline void require_positive(double value, const std::string& field) {
  scene_require(std::isfinite(value) && value > 0,
                field + " must be positive and finite, got " + std::to_string(value));
}

inline void require_finite(double value, const std::string& field) {
  scene_require(std::isfinite(value), field + " must be finite, got " + std::to_string(value));
}

inline void require_finite(const Eigen::Vector2d& value, const std::string& field) {
  scene_require(value.allFinite(), field + " must be finite");
}

// value in [lo, hi], finite.
inline void require_in(double value, double lo, double hi, const std::string& field) {
  scene_require(std::isfinite(value) && value >= lo && value <= hi,
                field + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                    "], got " + std::to_string(value));
}

inline Eigen::Vector2d heading(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }

int add_vertex(Mesh& mesh, const Eigen::Vector2d& xy, double z);

// A vertical prism over a convex CCW outline: sides, top and bottom.
void add_prism(Mesh& mesh, const Polygon& outline, double z_bottom, double z_top);

// A prism of any orientation: the convex planar polygon `cap` and its copy moved by `offset`,
// with the sides between them.
void add_extrusion(Mesh& mesh, const std::vector<Eigen::Vector3d>& cap,
                   const Eigen::Vector3d& offset);

// A regular n-gon of circumradius r around `center` in the plane spanned by unit vectors u, v,
// with one side parallel to u at the -v extreme (a wheel's flat where it meets the road).
std::vector<Eigen::Vector3d> regular_polygon(const Eigen::Vector3d& center,
                                             const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                                             double r, int n);

// Truth for an obstacle with this footprint whose top is `height` over `ground_height`.
PositiveObstacle box_truth(const Rectangle& footprint, double height, double ground_height);

// Throws naming `name` when the footprint leaves the ground or touches a hole.
void check_placement(const Scene& scene, const Polygon& footprint, const std::string& name);

// Lowest ground under a footprint, so an obstacle's base can sink below it on any terrain.
double lowest_ground(const Scene& scene, const Polygon& footprint);

// The rectangle `width` across centred on the segment start->end (length along it).
Rectangle segment_rectangle(const Eigen::Vector2d& start, const Eigen::Vector2d& end, double width);

}  // namespace relief::sim
