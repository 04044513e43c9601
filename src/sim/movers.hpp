#pragma once
// Movers for the scanner and the truth (movers.cpp).
#include <vector>

#include "relief/sim/scene.hpp"
#include "sim/oriented_box.hpp"

namespace relief::sim {

// The mover as a positive obstacle at time t: its outer box on the ground under its centre.
PositiveObstacle mover_truth(const Scene& scene, const MoverSpec& mover, double t);

// The boxes the lidar sees of the mover at time t, world frame: one for a pedestrian; body,
// cabin and four wheels for a car.
void append_mover_boxes(const Scene& scene, const MoverSpec& mover, double t,
                        std::vector<OrientedBox>& boxes);

}  // namespace relief::sim
