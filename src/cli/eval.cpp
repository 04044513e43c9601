#include "cli/eval.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <tuple>

#include "cluster/clustering.hpp"
#include "sim/polygon.hpp"

namespace relief::cli {

namespace {

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double angle_between(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2 * std::numbers::pi);
  return d > std::numbers::pi ? 2 * std::numbers::pi - d : d;
}

bool edge_matches(const HoleEdge& truth, const HoleEdge& detected) {
  return segment_distance(detected.center, truth.ends[0], truth.ends[1]) < 0.5 &&
         angle_between(truth.normal_yaw, detected.normal_yaw) < std::numbers::pi / 4;
}

double edge_error(const HoleEdge& truth, const HoleEdge& detected) {
  const Eigen::Vector2d normal(std::cos(truth.normal_yaw), std::sin(truth.normal_yaw));
  return std::abs((detected.center - truth.center).dot(normal));
}

void add(std::vector<double>& abs_err, std::vector<double>& rel_err, double detected, double truth) {
  abs_err.push_back(std::abs(detected - truth));
  rel_err.push_back(truth != 0 ? std::abs(detected - truth) / std::abs(truth) : 0.0);
}

// A truth box's footprint, from its centre, sizes and yaw (CCW), grown by `margin` on every side.
sim::Polygon footprint(const PositiveObstacle& box, double margin) {
  const Eigen::Vector2d along(std::cos(box.yaw), std::sin(box.yaw)), across(-along.y(), along.x());
  const Eigen::Vector2d c = box.center.head<2>(), l = (0.5 * box.length + margin) * along,
                        w = (0.5 * box.width + margin) * across;
  return {c - l - w, c + l - w, c + l + w, c - l + w};
}

// Which obstacle each truth box belongs to: boxes of one kind whose footprints overlap are one
// (a hedge planted as overlapping runs along a curve, an L of two walls). The lowest index of
// each group names it.
std::vector<std::int32_t> truth_objects(const sim::GroundTruth& truth) {
  const std::int32_t n = std::int32_t(truth.positives.size());
  std::vector<std::int32_t> object(truth.positives.size());
  std::iota(object.begin(), object.end(), 0);
  const auto kind = [&](std::int32_t t) {
    return std::size_t(t) < truth.positive_kinds.size() ? truth.positive_kinds[std::size_t(t)] : "";
  };
  for (std::int32_t a = 0; a < n; ++a)
    for (std::int32_t b = a + 1; b < n; ++b)
      if (kind(a) == kind(b) && sim::convex_overlap(footprint(truth.positives[std::size_t(a)], 0),
                                                    footprint(truth.positives[std::size_t(b)], 0)))
        link_cells(object, a, b);  // the clustering's union-find: the root is the lowest index
  for (std::int32_t t = 0; t < n; ++t) object[std::size_t(t)] = find_root(object, t);
  return object;
}

}  // namespace

void mark_seen(const sim::GroundTruth& truth, const sim::Scan& scan, const Eigen::Isometry3d& T_world_sensor,
               std::vector<bool>& seen) {
  seen.resize(truth.positives.size(), false);
  std::vector<sim::Polygon> grown;  // each truth's footprint, kSeenMargin wider
  for (const PositiveObstacle& box : truth.positives) grown.push_back(footprint(box, kSeenMargin));
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan.surface[i] != sim::Surface::obstacle && scan.surface[i] != sim::Surface::moving) continue;
    const Eigen::Vector3d p = T_world_sensor * Eigen::Vector3d(scan.xyzi[4 * i], scan.xyzi[4 * i + 1],
                                                               scan.xyzi[4 * i + 2]);
    for (std::size_t t = 0; t < truth.positives.size(); ++t) {
      const PositiveObstacle& box = truth.positives[t];
      if (std::abs(p.z() - box.center.z()) <= 0.5 * box.height + kSeenMargin &&
          sim::contains_convex(grown[t], p.head<2>()))
        seen[t] = true;
    }
  }
}

SceneScore score(const std::string& type, const sim::GroundTruth& truth, const FrameResult& result,
                 const Eigen::Vector2d& robot_xy, double radius, double min_height,
                 const std::vector<bool>* seen) {
  SceneScore s;
  s.type = type;
  std::vector<bool> used_pos(result.positives.size()), used_neg(result.negatives.size()),
      used_trench(result.trenches.size());
  const auto in_range = [&](const Eigen::Vector2d& xy) { return (xy - robot_xy).norm() <= radius; };

  // Every (truth, detection) pair within the truth's tolerance, nearest first: a detection
  // between two truths goes to the nearer one, and the other truth is missed, not found twice.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t t = 0; t < truth.positives.size(); ++t) {
    const PositiveObstacle& box = truth.positives[t];
    if (box.height < min_height) continue;
    const double tolerance = std::max(0.5, 0.5 * box.length);
    for (std::size_t k = 0; k < result.positives.size(); ++k) {
      const double d = (result.positives[k].center.head<2>() - box.center.head<2>()).norm();
      if (d < tolerance) pairs.emplace_back(d, t, k);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> match(truth.positives.size(), -1);
  for (const auto& [d, t, k] : pairs)
    if (match[t] < 0 && !used_pos[k]) match[t] = int(k), used_pos[k] = true;
  // An obstacle of several boxes is scored once: in range when one of its boxes is, found when
  // one of them was matched; the sizes are those of every box matched in range.
  const std::vector<std::int32_t> object = truth_objects(truth);
  std::vector<int> object_state(truth.positives.size(), 0);  // at its first box: 1 scored, 2 found
  std::vector<bool> object_seen(truth.positives.size(), seen == nullptr);
  for (std::size_t t = 0; t < truth.positives.size(); ++t) {
    const PositiveObstacle& box = truth.positives[t];
    if (!in_range(box.center.head<2>()) || box.height < min_height) continue;
    object_state[object[t]] = std::max(object_state[object[t]], match[t] < 0 ? 1 : 2);
    if (seen && t < seen->size() && (*seen)[t]) object_seen[object[t]] = true;
    if (match[t] < 0) continue;
    const PositiveObstacle& d = result.positives[std::size_t(match[t])];
    KindScore& kind = s.by_kind[t < truth.positive_kinds.size() ? truth.positive_kinds[t] : ""];
    // An extent flagged a lower bound is kept apart, as detected - truth, which must not be positive.
    const auto extent = [&](bool bound, double detected, double true_size, std::vector<double>& err,
                            std::vector<double>& rel, std::vector<double>& kind_err) {
      if (bound) return s.extent_bound_excess.push_back(detected - true_size);
      add(err, rel, detected, true_size);
      kind_err.push_back(err.back());
    };
    extent(d.length_is_lower_bound, d.length, box.length, s.length_err, s.length_rel, kind.length_err);
    extent(d.width_is_lower_bound, d.width, box.width, s.width_err, s.width_rel, kind.width_err);
    extent(d.height_is_lower_bound, d.height, box.height, s.height_err, s.height_rel, kind.height_err);
  }
  for (std::size_t t = 0; t < truth.positives.size(); ++t) {
    if (object_state[t] == 0) continue;
    KindScore& kind = s.by_kind[t < truth.positive_kinds.size() ? truth.positive_kinds[t] : ""];
    if (object_state[t] == 1 && !object_seen[t]) {
      ++s.hidden, ++kind.hidden;
      continue;
    }
    ++s.truths, ++kind.truths;
    if (object_state[t] == 2) ++s.found, ++kind.found;
  }
  // A detection left over whose centre lies on a truth obstacle (within kPieceMargin of its
  // footprint) is a piece of it, not a false obstacle: an obstacle reported in parts.
  for (std::size_t k = 0; k < result.positives.size(); ++k) {
    if (used_pos[k]) continue;
    const Eigen::Vector2d c = result.positives[k].center.head<2>();
    for (const PositiveObstacle& box : truth.positives)
      if (box.height >= min_height && sim::contains_convex(footprint(box, kPieceMargin), c)) {
        used_pos[k] = true;
        ++s.pieces;
        break;
      }
  }
  const auto match_edge = [&](const HoleEdge& edge, auto& list, std::vector<bool>& used) {
    for (std::size_t k = 0; k < list.size(); ++k)
      if (!used[k] && edge_matches(edge, list[k].edge)) {
        used[k] = true;
        return int(k);
      }
    return -1;
  };
  for (const NegativeObstacle& t : truth.negatives) {
    const int k = match_edge(t.edge, result.negatives, used_neg);
    if (k < 0) match_edge(t.edge, result.trenches, used_trench);  // the wrong type: not found, not false
    if (!in_range(t.edge.center)) continue;
    ++s.truths;
    if (k < 0) continue;
    ++s.found;
    const NegativeObstacle& found = result.negatives[std::size_t(k)];
    s.edge_err.push_back(edge_error(t.edge, found.edge));
    if (found.depth_is_lower_bound)
      s.depth_bound_excess.push_back(found.depth - t.depth);
    else
      add(s.depth_err, s.depth_rel, found.depth, t.depth);
  }
  for (const Trench& t : truth.trenches) {
    const int k = match_edge(t.edge, result.trenches, used_trench);
    if (k < 0) match_edge(t.edge, result.negatives, used_neg);
    if (!in_range(t.edge.center)) continue;
    ++s.truths;
    if (k < 0) continue;
    ++s.found;
    add(s.span_err, s.span_rel, result.trenches[k].span, t.span);
    s.edge_err.push_back(edge_error(t.edge, result.trenches[k].edge));
  }
  for (bool u : used_pos) s.false_obstacles += !u;
  for (bool u : used_neg) s.false_obstacles += !u;
  for (bool u : used_trench) s.false_obstacles += !u;
  return s;
}

}  // namespace relief::cli
