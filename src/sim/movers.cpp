// Things that move at constant velocity: where they are at a time, their truth, and the boxes
// the scanner intersects at a scan's time.
#include "sim/movers.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/car_shape.hpp"
#include "sim/scene_parts.hpp"

namespace relief::sim {

namespace {

// A walking adult: 0.35 m chest to back, 0.5 m shoulder to shoulder, 1.75 m tall.
constexpr double kPedestrianDepth = 0.35, kPedestrianWidth = 0.5, kPedestrianHeight = 1.75;

}  // namespace

Eigen::Vector2d position_at(const MoverSpec& mover, double t) {
  return mover.start + mover.speed * std::max(0.0, t - mover.start_time) * heading(mover.heading);
}

void Scene::check_movers() const {
  for (std::size_t i = 0; i < spec_.movers.size(); ++i) {
    const MoverSpec& mover = spec_.movers[i];
    const std::string name = "movers[" + std::to_string(i) + "]";
    scene_require(mover.kind == MoverKind::pedestrian || mover.kind == MoverKind::car,
                  name + ".kind must be pedestrian or car");
    require_finite(mover.start, name + ".start");
    require_finite(mover.heading, name + ".heading");
    scene_require(std::isfinite(mover.speed) && mover.speed >= 0,
                  name + ".speed must be >= 0 and finite, got " + std::to_string(mover.speed));
    require_finite(mover.start_time, name + ".start_time");
    if (mover.kind == MoverKind::car) check_car_shape(mover.car, name + ".car");
  }
}

GroundTruth Scene::truth_at(double t) const {
  scene_require(std::isfinite(t), "truth_at: t must be finite");
  GroundTruth truth = truth_;
  for (const MoverSpec& mover : spec_.movers)
    truth.add_positive(mover_truth(*this, mover, t), mover.kind == MoverKind::car ? "car" : "pedestrian");
  return truth;
}

PositiveObstacle mover_truth(const Scene& scene, const MoverSpec& mover, double t) {
  const Eigen::Vector2d center = position_at(mover, t);
  const double ground = scene.ground_height(center);
  if (mover.kind == MoverKind::car)
    return box_truth({center, mover.car.length, mover.car.width, mover.heading}, mover.car.height,
                     ground);
  return box_truth({center, kPedestrianDepth, kPedestrianWidth, mover.heading},
                   kPedestrianHeight, ground);
}

void append_mover_boxes(const Scene& scene, const MoverSpec& mover, double t,
                        std::vector<OrientedBox>& boxes) {
  const Eigen::Vector2d center = position_at(mover, t);
  if (mover.kind == MoverKind::car) {
    const CarShape shape = car_shape(scene, mover.car, center, mover.heading);
    boxes.push_back(shape.body);
    boxes.push_back(shape.cabin);
    for (const OrientedBox& wheel : shape.wheel_boxes()) boxes.push_back(wheel);
    return;
  }
  const double ground = scene.ground_height(center);
  boxes.push_back(upright_box({center, kPedestrianDepth, kPedestrianWidth, mover.heading},
                              ground - 0.01, ground + kPedestrianHeight));
}

}  // namespace relief::sim
