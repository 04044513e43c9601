#pragma once
// The parts of eq. 4 that depend on the pose only, shared by the CPU mapper and the OpenCL
// backend (which uploads them for its kernels).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "relief/mapper.hpp"
#include "relief/pose.hpp"
#include "relief/sensor_model.hpp"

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

  PointMeasurement measure(const Eigen::Vector3d& p, const SensorModel& sensor) const {
    const double height = rotation.row(2).dot(p) + translation.z();  // eq. 3, P = [0 0 1]
    // Sensor term J_S Σ_S J_S^T with J_S = P R and Σ_S = σ_r² u uᵀ + (r σ_θ)² (I - u uᵀ):
    // range noise along the beam direction u, divergence across it.
    const double r2 = p.squaredNorm();
    const double c = r2 > 0 ? rotation.row(2).dot(p) / std::sqrt(r2) : 0.0;  // z of u in the map
    const double sensor_term = sensor.range_sigma * sensor.range_sigma * c * c +
                               r2 * sensor.beam_divergence * sensor.beam_divergence * (1.0 - c * c);
    // Rotation term J_R Σ_R J_R^T; yaw does not move a height.
    const Eigen::Vector2d j_r(dz_droll.dot(p), dz_dpitch.dot(p));
    const double rotation_term = j_r.dot(sigma_roll_pitch * j_r);
    // Translation term J_r Σ_r J_r^T with J_r = P.
    return {height, sensor_term + rotation_term + sigma_z2};
  }
};

}  // namespace relief
