// Condition analysis of obstacle crossing: each obstacle against the robot's geometry, with the
// rule that decided it.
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
    if (trench.span <= robot.max_gap) {
      trench.crossing = {true, compare("span", trench.span, "<=", "max_gap", robot.max_gap)};
    } else if (trench.depth && *trench.depth <= robot.max_drop && *trench.depth <= robot.max_step_height) {
      trench.crossing = {true, compare("depth", *trench.depth, "<=", "max_drop and max_step_height",
                                       std::min(robot.max_drop, robot.max_step_height))};
    } else {
      trench.crossing = {false, compare("span", trench.span, ">", "max_gap", robot.max_gap)};
    }
  }
}

}  // namespace relief
