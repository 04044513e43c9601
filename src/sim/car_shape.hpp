#pragma once
// The shape of a car, shared by parked cars (meshes, street_objects.cpp) and moving ones
// (analytic boxes, movers.cpp), so that both look the same to the lidar.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "relief/sim/scene.hpp"
#include "sim/oriented_box.hpp"

namespace relief::sim {

struct CarShape {
  OrientedBox body;   // clearance up to the belt line, full length and width
  OrientedBox cabin;  // belt line up to the roof: 55 % of the length, 90 % of the width
  std::array<Eigen::Vector3d, 4> wheel_centers;  // axle centres, world frame
  Eigen::Vector3d forward = Eigen::Vector3d::UnitX(), left = Eigen::Vector3d::UnitY();
  double wheel_radius = 0, wheel_width = 0;

  // The wheels as boxes (2 r long and high, wheel_width across), for the analytic movers.
  std::array<OrientedBox, 4> wheel_boxes() const;
};

// The car's parts with its centre at `center` facing `yaw`: the body level at the ground under
// the centre, each wheel standing on the ground under it (sunk 1 cm, so no ray slips under a
// wheel on uneven ground).
CarShape car_shape(const Scene& scene, const CarSpec& car, const Eigen::Vector2d& center,
                   double yaw);

// Throws relief::Error naming `name`.field for a size that is not finite or cannot be built
// (the cabin on the body, wheels that reach the body and fit under it). Does not check the
// centre and yaw.
void check_car_shape(const CarSpec& car, const std::string& name);

}  // namespace relief::sim
