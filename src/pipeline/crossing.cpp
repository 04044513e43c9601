// Condition analysis of obstacle crossing: each obstacle against the robot's geometry, with the
// rule that decided it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "pipeline/stages.hpp"

namespace relief {

namespace {
std::string compare(const char* what, double value, const char* op, const char* limit, double bound) {
  char text[160];
  std::snprintf(text, sizeof(text), "%s %.3f m %s %s %.3f m", what, value, op, limit, bound);
  return text;
}
// How far a wheel sinks into a gap of `span` (m): narrower than the wheel, it rests on both rims
// and dips by its sag, r - sqrt(r² - (span / 2)²); wider, it drops to the floor (infinity here).
double wheel_sag(double radius, double span) {
  return span < 2 * radius ? radius - std::sqrt(radius * radius - 0.25 * span * span) : INFINITY;
}
}  // namespace

void assess_crossing(const RobotConfig& robot, FrameResult& result) {
  for (PositiveObstacle& box : result.positives) {
    // A wheeled robot climbs a step up to max_step_height; anything taller must be avoided.
    const bool ok = box.height <= robot.max_step_height;
    box.crossing = {ok, compare("height", box.height, ok ? "<=" : ">", "max_step_height", robot.max_step_height)};
  }
  for (NegativeObstacle& hole : result.negatives) {
    if (hole.depth_is_lower_bound && hole.depth <= robot.max_drop) {
      hole.crossing = {false, compare("depth", hole.depth, ">=", "(floor unseen) vs max_drop", robot.max_drop)};
      continue;
    }
    const bool ok = hole.depth <= robot.max_drop;
    hole.crossing = {ok, compare("depth", hole.depth, ok ? "<=" : ">", "max_drop", robot.max_drop)};
  }
  for (Trench& trench : result.trenches) {
    // Beyond max_gap the wheels go down: by the trench's depth, or by their sag when the trench is
    // narrower than a wheel. They must then drive down (max_drop) and climb out (max_step_height).
    const double climb = std::min(robot.max_drop, robot.max_step_height);
    const double sag = wheel_sag(robot.wheel_radius, trench.span);
    const bool to_floor = trench.depth && *trench.depth <= sag;
    const double drop = to_floor ? *trench.depth : sag;
    if (trench.span <= robot.max_gap) {
      trench.crossing = {true, compare("span", trench.span, "<=", "max_gap", robot.max_gap)};
    } else if (drop <= climb) {
      trench.crossing = {true, compare(to_floor ? "depth" : "wheel sag", drop, "<=", "max_drop and max_step_height", climb)};
    } else {
      trench.crossing = {false, compare("span", trench.span, ">", "max_gap", robot.max_gap)};
    }
  }
}

}  // namespace relief
