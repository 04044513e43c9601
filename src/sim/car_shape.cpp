// A generic car: proportions of a compact hatchback or saloon (belt line at 60 % of the height
// above the underbody, a cabin over the middle 55 % of the length, axles 0.75 m in from the
// bumpers, wheels flush with the sides).
#include "sim/car_shape.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/scene_parts.hpp"

namespace relief::sim {

namespace {

constexpr double kBelt = 0.6;          // belt line, as a share of clearance..height
constexpr double kCabinLength = 0.55;  // shares of the body's length and width
constexpr double kCabinWidth = 0.9;
constexpr double kCabinShift = -0.08;  // cabin centre behind the car's centre, share of length
constexpr double kAxleInset = 0.75;    // m from the bumper to the axle
constexpr double kWheelSink = 0.01;    // m into the ground

}  // namespace

std::array<OrientedBox, 4> CarShape::wheel_boxes() const {
  std::array<OrientedBox, 4> boxes;
  for (int i = 0; i < 4; ++i) {
    boxes[i].center = wheel_centers[i];
    boxes[i].axes << forward, left, Eigen::Vector3d::UnitZ();
    boxes[i].half << wheel_radius, 0.5 * wheel_width, wheel_radius;
  }
  return boxes;
}

CarShape car_shape(const Scene& scene, const CarSpec& car, const Eigen::Vector2d& center,
                   double yaw) {
  CarShape shape;
  const Eigen::Vector2d ahead = heading(yaw), across(-ahead.y(), ahead.x());
  shape.forward << ahead, 0;
  shape.left << across, 0;
  shape.wheel_radius = car.wheel_radius;
  shape.wheel_width = car.wheel_width;
  const double ground = scene.ground_height(center);
  const double belt = car.clearance + kBelt * (car.height - car.clearance);
  shape.body = upright_box({center, car.length, car.width, yaw}, ground + car.clearance,
                           ground + belt);
  shape.cabin = upright_box({center + kCabinShift * car.length * ahead, kCabinLength * car.length,
                             kCabinWidth * car.width, yaw},
                            ground + belt, ground + car.height);
  const double inset =
      std::clamp(kAxleInset, car.wheel_radius, 0.5 * car.length - car.wheel_radius);
  const double axle = 0.5 * car.length - inset, side = 0.5 * (car.width - car.wheel_width);
  // Every wheel's lowest point (the 12-gon's bottom flat, whose apothem is the radius, or the
  // box's bottom) lies kWheelSink below the ground under it.
  int i = 0;
  for (double f : {1.0, -1.0}) {
    for (double l : {1.0, -1.0}) {
      const Eigen::Vector2d xy = center + f * axle * ahead + l * side * across;
      shape.wheel_centers[i++] << xy, scene.ground_height(xy) - kWheelSink + car.wheel_radius;
    }
  }
  return shape;
}

void check_car_shape(const CarSpec& car, const std::string& name) {
  require_positive(car.length, name + ".length");
  require_positive(car.width, name + ".width");
  require_positive(car.height, name + ".height");
  require_in(car.clearance, 0, 0.9 * car.height, name + ".clearance");
  require_positive(car.wheel_radius, name + ".wheel_radius");
  scene_require(2 * car.wheel_radius > car.clearance && 2 * car.wheel_radius <= car.height,
                name + ".wheel_radius must be in (clearance / 2, height / 2], got " +
                    std::to_string(car.wheel_radius));
  scene_require(4 * car.wheel_radius < car.length,
                name + ".length must exceed 4 wheel radii (two wheels per side), got " +
                    std::to_string(car.length));
  require_in(car.wheel_width, 1e-3, 0.5 * car.width, name + ".wheel_width");
}

}  // namespace relief::sim
