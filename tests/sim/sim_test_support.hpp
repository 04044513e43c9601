#pragma once
// Helpers the simulator tests share: a noiseless lidar with a chosen beam table, a sensor pose
// at a point, and a scan point as a vector.
#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "relief/sim/lidar.hpp"

namespace relief::sim::test {

inline LidarModel ideal_model(std::vector<double> elevations, int columns) {
  LidarModel model;
  model.name = "test";
  model.elevations_deg = std::move(elevations);
  model.columns = columns;
  model.range_sigma = 0;
  return model;
}

inline Eigen::Isometry3d sensor_at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << x, y, z;
  return T;
}

inline Eigen::Vector3d point_of(const Scan& scan, std::size_t i) {
  return {scan.xyzi[4 * i], scan.xyzi[4 * i + 1], scan.xyzi[4 * i + 2]};
}

}  // namespace relief::sim::test
