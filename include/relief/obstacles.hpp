#pragma once
// What relief reports: positive obstacles as boxes, negative obstacles with depth, trenches with
// span. World frame, metres, radians. The simulator's ground truth uses the same types.
#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

namespace relief {

struct Crossing {
  bool crossable = false;
  std::string reason;  // the limiting rule, e.g. "height 0.32 m > max_step_height 0.15 m"
};

struct PositiveObstacle {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // box centre (z: half-way up from the ground)
  double length = 0, width = 0, height = 0;           // length >= width
  double yaw = 0;                                     // of the length axis, in [-pi/2, pi/2)
  std::array<Eigen::Vector2d, 4> footprint{};         // corners, counter-clockwise
  double ground_height = 0;                           // m, ground under the box
  int cells = 0;
  // The obstacle's top is out of the sensor's view and no face along that axis is in it, or a
  // nearer obstacle hides what lies beyond one of its ends along that axis, or the map ends there:
  // the extent is what the sensor saw, and it may go on (a box taller than the sensor seen from the
  // front; a kerb behind a parked car, or running on past the map).
  bool length_is_lower_bound = false, width_is_lower_bound = false;
  // The obstacle's top reaches the sensor's highest beam (sensor.top_elevation): it may go on
  // above, and `height` is what that beam shows (a pole, a wall or a person seen from nearby).
  bool height_is_lower_bound = false;
  Crossing crossing;
};

// Common to negative obstacles and trenches: the near edge seen from the robot (paper eq. 9).
struct HoleEdge {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // C
  std::array<Eigen::Vector2d, 2> ends{};             // v1, v2
  double normal_yaw = 0;  // heading of the edge normal, pointing from the robot into the hole
  double width = 0;       // |v1 v2|
  double base_height = 0; // m, ground height at the edge
};

struct NegativeObstacle {
  HoleEdge edge;
  double depth = 0;                  // m below the ground over the hole (on level ground: the base height)
  bool depth_is_lower_bound = false; // the floor was not seen; depth is what the rays prove
  int cells = 0;
  Crossing crossing;
};

struct Trench {
  HoleEdge edge;
  double span = 0;                   // m across, near edge to far edge
  std::optional<double> depth;       // m below the ground over it, when the bottom was seen
  int cells = 0;
  Crossing crossing;
};

}  // namespace relief
