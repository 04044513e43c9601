#include "sim/convex_hull_3d.hpp"

#include <algorithm>
#include <set>
#include <utility>

#include "relief/error.hpp"

namespace relief::sim {

namespace {

struct Face {
  std::array<int, 3> v;
  Eigen::Vector3d normal;  // outward, not normalised
  double offset;           // normal . p for p on the face
};

Face make_face(const std::vector<Eigen::Vector3d>& p, int a, int b, int c) {
  const Eigen::Vector3d normal = (p[b] - p[a]).cross(p[c] - p[a]);
  return {{a, b, c}, normal, normal.dot(p[a])};
}

int farthest(const std::vector<Eigen::Vector3d>& p, auto distance) {
  int best = 0;
  for (int i = 1; i < int(p.size()); ++i)
    if (distance(p[i]) > distance(p[best])) best = i;
  return best;
}

}  // namespace

std::vector<std::array<int, 3>> convex_hull_3d(const std::vector<Eigen::Vector3d>& p) {
  if (p.size() < 4)
    throw Error("convex_hull_3d: needs at least 4 points, got " + std::to_string(p.size()));
  // A first tetrahedron from extreme points keeps the start well conditioned.
  const int i0 = 0;
  const int i1 = farthest(p, [&](const Eigen::Vector3d& q) { return (q - p[i0]).squaredNorm(); });
  const Eigen::Vector3d axis = (p[i1] - p[i0]).normalized();
  const int i2 =
      farthest(p, [&](const Eigen::Vector3d& q) { return (q - p[i0]).cross(axis).squaredNorm(); });
  const Eigen::Vector3d plane = (p[i1] - p[i0]).cross(p[i2] - p[i0]);
  const int i3 =
      farthest(p, [&](const Eigen::Vector3d& q) { return std::abs(plane.dot(q - p[i0])); });
  double scale = 0;
  for (const auto& q : p) scale = std::max(scale, (q - p[i0]).norm());
  const double eps = 1e-10 * scale * scale * scale;
  if (std::abs(plane.dot(p[i3] - p[i0])) <= eps)
    throw Error("convex_hull_3d: the points are coplanar");

  std::vector<Face> faces;
  const Eigen::Vector3d inside = 0.25 * (p[i0] + p[i1] + p[i2] + p[i3]);
  for (auto [a, b, c] : {std::array{i0, i1, i2}, std::array{i0, i1, i3}, std::array{i0, i2, i3},
                         std::array{i1, i2, i3}}) {
    Face face = make_face(p, a, b, c);
    if (face.normal.dot(inside) > face.offset) face = make_face(p, a, c, b);  // face outward
    faces.push_back(face);
  }

  for (int i = 0; i < int(p.size()); ++i) {
    if (i == i0 || i == i1 || i == i2 || i == i3) continue;
    // Faces that see the new point go; the edges between a seen and an unseen face (the
    // horizon) are joined to the point. A seen face's edge (a, b) is on the horizon when the
    // reverse edge (b, a) does not belong to another seen face.
    std::vector<Face> kept;
    std::set<std::pair<int, int>> seen_edges;
    for (const Face& face : faces) {
      if (face.normal.dot(p[i]) - face.offset > eps) {
        for (int k = 0; k < 3; ++k) seen_edges.insert({face.v[k], face.v[(k + 1) % 3]});
      } else {
        kept.push_back(face);
      }
    }
    if (seen_edges.empty()) continue;  // inside the hull
    for (const auto& [a, b] : seen_edges)
      if (!seen_edges.count({b, a})) kept.push_back(make_face(p, a, b, i));
    faces = std::move(kept);
  }

  std::vector<std::array<int, 3>> triangles;
  triangles.reserve(faces.size());
  for (const Face& face : faces) triangles.push_back(face.v);
  return triangles;
}

}  // namespace relief::sim
