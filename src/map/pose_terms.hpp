#pragma once
// The parts of eq. 4 that depend on the pose only, shared by the CPU mapper and the OpenCL
// backend: both put them into the mapping parameter block that kernels/point_measure.cl reads
// (src/map/point_measure.hpp).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "relief/pose.hpp"

namespace relief {

// d z / d(roll, pitch) rows, Σ_R and Σ_r(z, z).
struct PoseTerms {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;  // z measured from the height origin
  Eigen::Vector3d dz_droll, dz_dpitch;
  Eigen::Matrix2d sigma_roll_pitch;
  double sigma_z2;

  // Heights from measure() are measured from world z = `height_origin` (the map's), subtracted
  // here in double: a float height at world z = 1e6 m has 6 cm steps.
  explicit PoseTerms(const Pose& pose, double height_origin = 0)
      : rotation(pose.T_world_sensor.linear()),
        translation(pose.T_world_sensor.translation() - Eigen::Vector3d(0, 0, height_origin)) {
    // R = Rz(yaw) Ry(pitch) Rx(roll); its z row is [-sθ, cθ sφ, cθ cφ] and does not depend on yaw.
    const double pitch = std::asin(std::clamp(-rotation(2, 0), -1.0, 1.0));
    const double roll = std::atan2(rotation(2, 1), rotation(2, 2));
    const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
    dz_droll = {0.0, cp * cr, -cp * sr};
    dz_dpitch = {-cp, -sp * sr, -sp * cr};
    sigma_roll_pitch = pose.covariance.block<2, 2>(3, 3);
    sigma_z2 = pose.covariance(2, 2);
  }
};

}  // namespace relief
