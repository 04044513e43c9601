#include "cli/eval.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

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

}  // namespace

SceneScore score(const std::string& type, const sim::GroundTruth& truth, const FrameResult& result,
                 const Eigen::Vector2d& robot_xy, double radius, double min_height) {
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
  for (std::size_t t = 0; t < truth.positives.size(); ++t) {
    const PositiveObstacle& box = truth.positives[t];
    if (!in_range(box.center.head<2>()) || box.height < min_height) continue;
    KindScore& kind = s.by_kind[t < truth.positive_kinds.size() ? truth.positive_kinds[t] : ""];
    ++s.truths, ++kind.truths;
    if (match[t] < 0) continue;
    ++s.found, ++kind.found;
    const PositiveObstacle& d = result.positives[std::size_t(match[t])];
    add(s.length_err, s.length_rel, d.length, box.length);
    add(s.width_err, s.width_rel, d.width, box.width);
    add(s.height_err, s.height_rel, d.height, box.height);
    kind.length_err.push_back(s.length_err.back());
    kind.width_err.push_back(s.width_err.back());
    kind.height_err.push_back(s.height_err.back());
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
