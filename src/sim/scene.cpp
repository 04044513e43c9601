// Scene construction: the ground grid, holes cut into it with real walls and floors, obstacles,
// and the ground truth read off the same geometry the rays will hit.
#include "relief/sim/scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "relief/error.hpp"
#include "sim/convex_hull_3d.hpp"
#include "sim/polygon.hpp"
#include "sim/random.hpp"
#include "sim/scene_parts.hpp"

namespace relief::sim {

namespace {

constexpr double kPi = std::numbers::pi;

void require(bool ok, const std::string& what) { scene_require(ok, what); }

// The wrap of relief's box convention, for a heading of a normal (any angle): (-pi, pi].
double wrap_angle(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }

// The hole edge that faces `robot` most directly (paper eq. 9's near edge), for a CCW outline.
HoleEdge near_edge(const Polygon& outline, const Eigen::Vector2d& robot) {
  std::size_t best = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d a = outline[i], b = outline[(i + 1) % outline.size()];
    const Eigen::Vector2d outward = Eigen::Vector2d(b.y() - a.y(), a.x() - b.x()).normalized();
    const Eigen::Vector2d to_robot = robot - 0.5 * (a + b);
    const double score = outward.dot(to_robot) / std::max(to_robot.norm(), 1e-12);
    if (score > best_score) {
      best_score = score;
      best = i;
    }
  }
  const Eigen::Vector2d a = outline[best], b = outline[(best + 1) % outline.size()];
  HoleEdge edge;
  // Walking a CCW outline keeps the hole on the left, so seen from outside looking in, the first
  // end is on the left.
  edge.ends = {a, b};
  edge.center = 0.5 * (a + b);
  const Eigen::Vector2d inward = Eigen::Vector2d(a.y() - b.y(), b.x() - a.x());
  edge.normal_yaw = std::atan2(inward.y(), inward.x());
  edge.width = (b - a).norm();
  return edge;
}

bool on_border(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double half_extent) {
  const double tol = 1e-9 * std::max(1.0, half_extent);
  for (int axis = 0; axis < 2; ++axis)
    for (double side : {-half_extent, half_extent})
      if (std::abs(a[axis] - side) < tol && std::abs(b[axis] - side) < tol) return true;
  return false;
}

}  // namespace

Scene::Scene(SceneSpec spec) : spec_(std::move(spec)) {
  const GroundSpec& g = spec_.ground;
  require_finite(g.grade, "ground.grade");
  require_finite(g.slope_yaw, "ground.slope_yaw");
  require(std::isfinite(g.roughness) && g.roughness >= 0, "ground.roughness must be >= 0");
  require_positive(g.min_wavelength, "ground.min_wavelength");
  require(std::isfinite(g.max_wavelength) && g.max_wavelength >= g.min_wavelength,
          "ground.max_wavelength must be >= ground.min_wavelength");
  require_positive(g.extent, "ground.extent");
  require(std::isfinite(g.cell) && g.cell >= 0 && g.cell <= g.extent,
          "ground.cell must be in [0, ground.extent]");
  require(g.extent / (g.cell > 0 ? g.cell : (g.roughness > 0 ? 0.2 : 2.0)) <= 4000,
          "ground.extent / ground.cell must be at most 4000 cells per side");
  require_finite(spec_.robot_start, "robot_start");
  require_finite(spec_.robot_yaw, "robot_yaw");
  build_ground_grid();
  build_holes();
  build_terrain_mesh();
  build_obstacles();
  build_street_objects();
  check_movers();
}

void Scene::build_ground_grid() {
  const GroundSpec& g = spec_.ground;
  const double wanted_cell = g.cell > 0 ? g.cell : (g.roughness > 0 ? 0.2 : 2.0);
  cells_ = std::max(1, int(std::lround(g.extent / wanted_cell)));
  cell_ = g.extent / cells_;
  grid_min_ = Eigen::Vector2d::Constant(-0.5 * g.extent);

  struct Wave {
    Eigen::Vector2d k;  // rad per metre along the wave's heading
    double amplitude, phase;
  };
  std::vector<Wave> waves;
  if (g.roughness > 0) {
    SceneRng rng(g.roughness_seed);
    double total = 0;
    for (int i = 0; i < 6; ++i) {
      const double wavelength = rng.uniform(g.min_wavelength, g.max_wavelength);
      const double direction = rng.uniform(0, 2 * kPi);
      waves.push_back({heading(direction) * (2 * kPi / wavelength), rng.uniform(0.5, 1.0),
                       rng.uniform(0, 2 * kPi)});
      total += waves.back().amplitude;
    }
    for (Wave& w : waves) w.amplitude *= g.roughness / total;  // |relief| <= roughness
  }
  const Eigen::Vector2d uphill = heading(g.slope_yaw);
  nodes_.resize(std::size_t(cells_ + 1) * (cells_ + 1));
  for (int j = 0; j <= cells_; ++j) {
    for (int i = 0; i <= cells_; ++i) {
      const Eigen::Vector2d xy = grid_min_ + cell_ * Eigen::Vector2d(i, j);
      double z = g.grade * uphill.dot(xy);
      for (const Wave& w : waves) z += w.amplitude * std::sin(w.k.dot(xy) + w.phase);
      nodes_[std::size_t(j) * (cells_ + 1) + i] = z;
    }
  }
}

double Scene::ground_height(const Eigen::Vector2d& xy) const {
  // Same triangulation as the mesh: each cell split along its (i, j)-(i+1, j+1) diagonal.
  const double u = std::clamp((xy.x() - grid_min_.x()) / cell_, 0.0, double(cells_));
  const double v = std::clamp((xy.y() - grid_min_.y()) / cell_, 0.0, double(cells_));
  const int i = std::min(int(u), cells_ - 1), j = std::min(int(v), cells_ - 1);
  const double fu = u - i, fv = v - j;
  const std::size_t row = cells_ + 1;
  const double z00 = nodes_[j * row + i], z10 = nodes_[j * row + i + 1];
  const double z01 = nodes_[(j + 1) * row + i], z11 = nodes_[(j + 1) * row + i + 1];
  if (fu >= fv) return z00 + fu * (z10 - z00) + fv * (z11 - z10);
  return z00 + fv * (z01 - z00) + fu * (z11 - z01);
}

double Scene::surface_height(const Eigen::Vector2d& xy) const {
  for (const HoleOutline& hole : holes_)
    if (contains_convex(hole.polygon, xy)) return ground_height(xy) - hole.depth;
  return ground_height(xy);
}

Eigen::Vector3d Scene::ground_normal(const Eigen::Vector2d& xy, double half_size) const {
  const Eigen::Vector2d dx(half_size, 0), dy(0, half_size);
  const double gx = (ground_height(xy + dx) - ground_height(xy - dx)) / (2 * half_size);
  const double gy = (ground_height(xy + dy) - ground_height(xy - dy)) / (2 * half_size);
  return Eigen::Vector3d(-gx, -gy, 1).normalized();
}

void Scene::build_holes() {
  const double half = 0.5 * spec_.ground.extent;
  const Polygon border = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  const auto inside_ground = [&](const Polygon& outline) {
    return std::all_of(outline.begin(), outline.end(), [&](const Eigen::Vector2d& p) {
      return std::abs(p.x()) < half && std::abs(p.y()) < half;
    });
  };
  const auto add_hole = [&](Polygon outline, double depth, const std::string& name) {
    require(is_convex_ccw(outline), name + " outline is not convex");
    for (std::size_t k = 0; k < holes_.size(); ++k)
      require(!convex_overlap(holes_[k].polygon, outline), name + " overlaps another hole");
    std::vector<bool> walls;
    for (std::size_t i = 0; i < outline.size(); ++i)
      walls.push_back(!on_border(outline[i], outline[(i + 1) % outline.size()], half));
    holes_.push_back({std::move(outline), depth});
    hole_walls_.push_back(std::move(walls));
  };
  const auto edge_truth = [&](const Polygon& outline) {
    HoleEdge edge = near_edge(outline, spec_.robot_start);
    edge.base_height = ground_height(edge.center);
    return edge;
  };

  for (std::size_t i = 0; i < spec_.pits.size(); ++i) {
    const PitSpec& pit = spec_.pits[i];
    const std::string name = "pits[" + std::to_string(i) + "]";
    require_finite(pit.center, name + ".center");
    require_finite(pit.yaw, name + ".yaw");
    require_positive(pit.length, name + ".length");
    require_positive(pit.width, name + ".width");
    require_positive(pit.depth, name + ".depth");
    require(std::isfinite(pit.irregularity) && pit.irregularity >= 0 && pit.irregularity <= 0.2,
            name + ".irregularity must be in [0, 0.2]");
    Polygon outline = corners({pit.center, pit.length, pit.width, pit.yaw});
    if (pit.irregularity > 0) {
      SceneRng rng(pit.seed);
      const double reach = pit.irregularity * std::min(pit.length, pit.width);
      for (auto& corner : outline) {
        const double r = reach * std::sqrt(rng.uniform(0, 1)), a = rng.uniform(0, 2 * kPi);
        corner += r * heading(a);
      }
    }
    require(inside_ground(outline), name + " does not fit on the ground");
    NegativeObstacle truth;
    truth.edge = edge_truth(outline);
    truth.depth = pit.depth;
    truth_.negatives.push_back(truth);
    add_hole(std::move(outline), pit.depth, name);
  }

  for (std::size_t i = 0; i < spec_.dropoffs.size(); ++i) {
    const DropoffSpec& drop = spec_.dropoffs[i];
    const std::string name = "dropoffs[" + std::to_string(i) + "]";
    require_finite(drop.edge_point, name + ".edge_point");
    require_finite(drop.normal_yaw, name + ".normal_yaw");
    require_positive(drop.step, name + ".step");
    require_positive(drop.truth_length, name + ".truth_length");
    const Eigen::Vector2d down = heading(drop.normal_yaw);
    const Eigen::Vector2d along(-down.y(), down.x());  // left of the normal
    // The lower side is on the left of the directed line edge_point -> edge_point - along.
    const Polygon outline = clip_left(border, drop.edge_point, drop.edge_point - along);
    require(outline.size() >= 3 && std::abs(signed_area(outline)) > 1e-6 &&
                signed_area(outline) < 0.999 * half * half * 4,
            name + " edge does not cross the ground");
    // Truth: the stretch of edge in front of the robot, clipped to the ground.
    const Eigen::Vector2d foot =
        drop.edge_point + along * along.dot(spec_.robot_start - drop.edge_point);
    double t_lo = -0.5 * drop.truth_length, t_hi = 0.5 * drop.truth_length;
    for (int axis = 0; axis < 2; ++axis) {
      if (std::abs(along[axis]) < 1e-12) continue;
      double t1 = (-half - foot[axis]) / along[axis], t2 = (half - foot[axis]) / along[axis];
      if (t1 > t2) std::swap(t1, t2);
      t_lo = std::max(t_lo, t1), t_hi = std::min(t_hi, t2);
    }
    NegativeObstacle truth;
    truth.edge.ends = {foot + t_hi * along, foot + t_lo * along};  // left end first
    truth.edge.center = 0.5 * (truth.edge.ends[0] + truth.edge.ends[1]);
    truth.edge.normal_yaw = wrap_angle(drop.normal_yaw);
    truth.edge.width = t_hi - t_lo;
    truth.edge.base_height = ground_height(truth.edge.center);
    truth.depth = drop.step;
    truth_.negatives.push_back(truth);
    add_hole(outline, drop.step, name);
  }

  for (std::size_t i = 0; i < spec_.trenches.size(); ++i) {
    const TrenchSpec& trench = spec_.trenches[i];
    const std::string name = "trenches[" + std::to_string(i) + "]";
    require_finite(trench.near_edge_center, name + ".near_edge_center");
    require_finite(trench.normal_yaw, name + ".normal_yaw");
    require_positive(trench.span, name + ".span");
    require_positive(trench.depth, name + ".depth");
    require_positive(trench.length, name + ".length");
    const Eigen::Vector2d into = heading(trench.normal_yaw);
    const Eigen::Vector2d along(-into.y(), into.x());
    const Eigen::Vector2d left = trench.near_edge_center + 0.5 * trench.length * along;
    const Eigen::Vector2d right = trench.near_edge_center - 0.5 * trench.length * along;
    Polygon outline = {left, right, right + trench.span * into, left + trench.span * into};
    require(inside_ground(outline), name + " does not fit on the ground");
    Trench truth;
    truth.edge = edge_truth(outline);
    truth.span = trench.span;
    truth.depth = trench.depth;
    truth_.trenches.push_back(truth);
    add_hole(std::move(outline), trench.depth, name);
  }
}

void Scene::build_terrain_mesh() {
  Mesh& mesh = terrain_;
  const int row = cells_ + 1;
  mesh.vertices.reserve(std::size_t(row) * row);
  for (int j = 0; j <= cells_; ++j)
    for (int i = 0; i <= cells_; ++i)
      add_vertex(mesh, grid_min_ + cell_ * Eigen::Vector2d(i, j), nodes_[std::size_t(j) * row + i]);

  struct Box2 {
    Eigen::Vector2d lo, hi;
  };
  std::vector<Box2> hole_boxes;
  for (const HoleOutline& hole : holes_) {
    Box2 box{hole.polygon[0], hole.polygon[0]};
    for (const auto& p : hole.polygon) box.lo = box.lo.cwiseMin(p), box.hi = box.hi.cwiseMax(p);
    hole_boxes.push_back(box);
  }

  const auto emit_polygon = [&](const Polygon& piece, double depth) {
    if (std::abs(signed_area(piece)) < 1e-12) return;  // slivers from clipping at a vertex
    const int first = int(mesh.vertices.size());
    for (const auto& p : piece) add_vertex(mesh, p, ground_height(p) - depth);
    for (int k = 1; k + 1 < int(piece.size()); ++k)
      mesh.triangles.emplace_back(first, first + k, first + k + 1);
  };
  // Splits a ground piece by the holes from `first_hole` on: what lies outside every hole stays
  // at ground height, what lies inside one becomes that hole's floor. Outside a convex outline
  // is the union of disjoint convex pieces, one per edge: right of edge k, left of edges < k.
  const auto split = [&](auto&& self, Polygon piece, std::size_t first_hole) -> void {
    Eigen::Vector2d lo = piece[0], hi = piece[0];
    for (const auto& p : piece) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    for (std::size_t h = first_hole; h < holes_.size(); ++h) {
      const Box2& box = hole_boxes[h];
      if ((hi.array() <= box.lo.array()).any() || (lo.array() >= box.hi.array()).any()) continue;
      const Polygon& outline = holes_[h].polygon;
      for (std::size_t e = 0; e < outline.size() && !piece.empty(); ++e) {
        const Eigen::Vector2d& a = outline[e];
        const Eigen::Vector2d& b = outline[(e + 1) % outline.size()];
        const Polygon outside = clip_left(piece, b, a);
        if (!outside.empty()) self(self, outside, h + 1);
        piece = clip_left(piece, a, b);
      }
      if (!piece.empty()) emit_polygon(piece, holes_[h].depth);
      return;
    }
    emit_polygon(piece, 0);
  };

  for (int j = 0; j < cells_; ++j) {
    for (int i = 0; i < cells_; ++i) {
      const int v00 = j * row + i, v10 = v00 + 1, v01 = v00 + row, v11 = v01 + 1;
      const Eigen::Vector2d p00 = grid_min_ + cell_ * Eigen::Vector2d(i, j);
      const Eigen::Vector2d p10 = p00 + Eigen::Vector2d(cell_, 0),
                            p01 = p00 + Eigen::Vector2d(0, cell_);
      const Eigen::Vector2d p11 = p00 + Eigen::Vector2d(cell_, cell_);
      const Eigen::Vector2d lo = p00, hi = p11;
      bool near_hole = false;
      for (const Box2& box : hole_boxes)
        near_hole |=
            !((hi.array() <= box.lo.array()).any() || (lo.array() >= box.hi.array()).any());
      if (!near_hole) {
        mesh.triangles.emplace_back(v00, v10, v11);
        mesh.triangles.emplace_back(v00, v11, v01);
        continue;
      }
      split(split, Polygon{p00, p10, p11}, 0);
      split(split, Polygon{p00, p11, p01}, 0);
    }
  }

  // Walls from the rim down to the floor. The rim is split where it crosses the grid's lines and
  // diagonals, so the wall top follows the piecewise-linear ground exactly and leaves no gap.
  for (std::size_t h = 0; h < holes_.size(); ++h) {
    const Polygon& outline = holes_[h].polygon;
    for (std::size_t e = 0; e < outline.size(); ++e) {
      if (!hole_walls_[h][e]) continue;
      const Eigen::Vector2d a = outline[e], b = outline[(e + 1) % outline.size()];
      std::vector<double> ts = {0.0, 1.0};
      const auto add_crossings = [&](double start, double end) {  // lines at multiples of cell_
        if (start == end) return;
        const double lo = std::min(start, end), hi = std::max(start, end);
        for (double k = std::ceil(lo / cell_); k * cell_ <= hi; ++k) {
          const double t = (k * cell_ - start) / (end - start);
          if (t > 0 && t < 1) ts.push_back(t);
        }
      };
      const Eigen::Vector2d la = a - grid_min_, lb = b - grid_min_;
      add_crossings(la.x(), lb.x());
      add_crossings(la.y(), lb.y());
      add_crossings(la.x() - la.y(), lb.x() - lb.y());
      std::sort(ts.begin(), ts.end());
      ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
      int previous_top = -1, previous_bottom = -1;
      for (double t : ts) {
        const Eigen::Vector2d p = a + t * (b - a);
        const double rim = ground_height(p);
        const int top = add_vertex(mesh, p, rim),
                  bottom = add_vertex(mesh, p, rim - holes_[h].depth);
        if (previous_top >= 0) {
          mesh.triangles.emplace_back(previous_top, previous_bottom, bottom);
          mesh.triangles.emplace_back(previous_top, bottom, top);
        }
        previous_top = top, previous_bottom = bottom;
      }
    }
  }
}

void Scene::build_obstacles() {
  const auto check_placement = [&](const Polygon& footprint, const std::string& name) {
    sim::check_placement(*this, footprint, name);
  };
  const auto lowest_ground = [&](const Polygon& footprint) {
    return sim::lowest_ground(*this, footprint);
  };

  for (std::size_t i = 0; i < spec_.boxes.size(); ++i) {
    const BoxSpec& box = spec_.boxes[i];
    const std::string name = "boxes[" + std::to_string(i) + "]";
    require_finite(box.center, name + ".center");
    require_finite(box.yaw, name + ".yaw");
    require_positive(box.length, name + ".length");
    require_positive(box.width, name + ".width");
    require_positive(box.height, name + ".height");
    const Rectangle rectangle{box.center, box.length, box.width, box.yaw};
    const Polygon footprint = corners(rectangle);
    check_placement(footprint, name);
    const double ground = ground_height(box.center);
    add_prism(obstacles_, footprint, lowest_ground(footprint) - 0.3, ground + box.height);
    truth_.add_positive(box_truth(rectangle, box.height, ground), "box");
  }

  for (std::size_t i = 0; i < spec_.rocks.size(); ++i) {
    const RockSpec& rock = spec_.rocks[i];
    const std::string name = "rocks[" + std::to_string(i) + "]";
    require_finite(rock.center, name + ".center");
    require_finite(rock.yaw, name + ".yaw");
    require_positive(rock.length, name + ".length");
    require_positive(rock.width, name + ".width");
    require_positive(rock.height, name + ".height");
    const Polygon bounds = corners({rock.center, rock.length, rock.width, rock.yaw});
    check_placement(bounds, name);

    // Points in the rock's frame (x along yaw, z up from the ground at the centre): a jittered
    // half-ellipsoid, an apex at full height, and a ring sunk 0.1 m into the ground.
    SceneRng rng(rock.seed);
    const double a = 0.5 * rock.length, b = 0.5 * rock.width, c = rock.height;
    std::vector<Eigen::Vector3d> local;
    for (int k = 0; k < 24; ++k) {
      const double z = rng.uniform(0, 1), angle = rng.uniform(0, 2 * kPi);
      const double r = std::sqrt(1 - z * z), scale = rng.uniform(0.75, 1.0);
      local.emplace_back(a * r * std::cos(angle) * scale, b * r * std::sin(angle) * scale,
                         c * z * scale);
    }
    local.emplace_back(rng.uniform(-0.15, 0.15) * a, rng.uniform(-0.15, 0.15) * b, c);
    for (int k = 0; k < 8; ++k) {
      const double angle = 2 * kPi * k / 8 + rng.uniform(-0.2, 0.2), scale = rng.uniform(0.85, 1.0);
      local.emplace_back(a * scale * std::cos(angle), b * scale * std::sin(angle), -0.1);
    }
    const double ground = ground_height(rock.center);
    const Eigen::Vector2d u = heading(rock.yaw), v(-u.y(), u.x());
    std::vector<Eigen::Vector3d> world;
    for (const auto& p : local) {
      const Eigen::Vector2d xy = rock.center + p.x() * u + p.y() * v;
      world.emplace_back(xy.x(), xy.y(), ground + p.z());
    }
    const auto hull = convex_hull_3d(world);
    const int first = int(obstacles_.vertices.size());
    for (const auto& p : world) obstacles_.vertices.emplace_back(p.cast<float>());
    for (const auto& t : hull)
      obstacles_.triangles.emplace_back(first + t[0], first + t[1], first + t[2]);

    // Truth: the outline of the hull above the ground plane z = ground (the paper measures
    // irregular obstacles by their outermost boundary): vertices above it and the points where
    // hull edges cross it.
    std::vector<Eigen::Vector2d> outline;
    double top = ground;
    for (const auto& t : hull) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d& p = world[t[k]];
        const Eigen::Vector3d& q = world[t[(k + 1) % 3]];
        if (p.z() >= ground) outline.push_back(p.head<2>()), top = std::max(top, p.z());
        if ((p.z() < ground) != (q.z() < ground)) {
          const double f = (ground - p.z()) / (q.z() - p.z());
          outline.push_back((p + f * (q - p)).head<2>());
        }
      }
    }
    const Rectangle footprint = min_area_rectangle(outline);
    const double ground_at_center = ground_height(footprint.center);
    truth_.add_positive(box_truth(footprint, top - ground_at_center, ground_at_center), "rock");
  }
}

}  // namespace relief::sim
