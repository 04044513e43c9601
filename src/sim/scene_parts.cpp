// Mesh pieces, truth boxes and placement checks shared by the scene builders.
#include "sim/scene_parts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace relief::sim {

int add_vertex(Mesh& mesh, const Eigen::Vector2d& xy, double z) {
  mesh.vertices.emplace_back(float(xy.x()), float(xy.y()), float(z));
  return int(mesh.vertices.size()) - 1;
}

void add_prism(Mesh& mesh, const Polygon& outline, double z_bottom, double z_top) {
  const int n = int(outline.size());
  const int first = int(mesh.vertices.size());
  for (const auto& p : outline) add_vertex(mesh, p, z_bottom);
  for (const auto& p : outline) add_vertex(mesh, p, z_top);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    mesh.triangles.emplace_back(first + i, first + j, first + n + j);
    mesh.triangles.emplace_back(first + i, first + n + j, first + n + i);
  }
  for (int i = 1; i + 1 < n; ++i) {
    mesh.triangles.emplace_back(first + n, first + n + i, first + n + i + 1);  // top, facing up
    mesh.triangles.emplace_back(first, first + i + 1, first + i);              // bottom, down
  }
}

void add_extrusion(Mesh& mesh, const std::vector<Eigen::Vector3d>& cap,
                   const Eigen::Vector3d& offset) {
  // Embree intersects both sides of a triangle, so the winding only has to be consistent.
  const int n = int(cap.size());
  const int first = int(mesh.vertices.size());
  for (const auto& p : cap) mesh.vertices.push_back(p.cast<float>());
  for (const auto& p : cap) mesh.vertices.push_back((p + offset).cast<float>());
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    mesh.triangles.emplace_back(first + i, first + j, first + n + j);
    mesh.triangles.emplace_back(first + i, first + n + j, first + n + i);
  }
  for (int i = 1; i + 1 < n; ++i) {
    mesh.triangles.emplace_back(first + n, first + n + i, first + n + i + 1);
    mesh.triangles.emplace_back(first, first + i + 1, first + i);
  }
}

std::vector<Eigen::Vector3d> regular_polygon(const Eigen::Vector3d& center,
                                             const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                                             double r, int n) {
  std::vector<Eigen::Vector3d> points;
  const double step = 2 * std::numbers::pi / n;
  for (int k = 0; k < n; ++k) {
    const double angle = -0.5 * std::numbers::pi + 0.5 * step + k * step;
    points.push_back(center + r * (std::cos(angle) * u + std::sin(angle) * v));
  }
  return points;
}

PositiveObstacle box_truth(const Rectangle& footprint, double height, double ground_height) {
  const Rectangle box = normalized(footprint);
  PositiveObstacle truth;
  truth.center = {box.center.x(), box.center.y(), ground_height + 0.5 * height};
  truth.length = box.length;
  truth.width = box.width;
  truth.height = height;
  truth.yaw = box.yaw;
  const Polygon corner_list = corners(box);
  std::copy(corner_list.begin(), corner_list.end(), truth.footprint.begin());
  truth.ground_height = ground_height;
  return truth;
}

void check_placement(const Scene& scene, const Polygon& footprint, const std::string& name) {
  const double half = 0.5 * scene.spec().ground.extent;
  for (const auto& p : footprint)
    scene_require(std::abs(p.x()) < half && std::abs(p.y()) < half,
                  name + " does not fit on the ground");
  for (const HoleOutline& hole : scene.holes())
    scene_require(!convex_overlap(hole.polygon, footprint), name + " stands in or over a hole");
}

double lowest_ground(const Scene& scene, const Polygon& footprint) {
  double z = std::numeric_limits<double>::infinity();
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  for (const auto& p : footprint) center += p / double(footprint.size());
  for (const auto& corner : footprint)
    for (double f : {0.0, 0.5, 1.0}) z = std::min(z, scene.ground_height(center + f * (corner - center)));
  return z;
}

Rectangle segment_rectangle(const Eigen::Vector2d& start, const Eigen::Vector2d& end,
                            double width) {
  const Eigen::Vector2d along = end - start;
  return {0.5 * (start + end), along.norm(), width, std::atan2(along.y(), along.x())};
}

}  // namespace relief::sim
