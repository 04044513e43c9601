#pragma once
// The sensor's pose in the world with its uncertainty.
#include <Eigen/Geometry>

namespace relief {

struct Pose {
  // Maps points from the sensor frame into the world frame (REP-103, z up).
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
  // Covariance of (x y z roll pitch yaw) in m² and rad²; the top-left 3x3 is Σ_r and the
  // bottom-right 3x3 is Σ_R of the paper's eq. 4.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double stamp = 0.0;  // seconds

  // A pose from translation and roll/pitch/yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
  static Pose from_xyz_rpy(double x, double y, double z, double roll, double pitch, double yaw,
                           double stamp = 0.0);
};

// Throws relief::Error naming the problem when the pose has non-finite entries, a rotation that
// is not orthonormal (|R^T R - I| > 1e-4) or a covariance that is not symmetric positive
// semi-definite.
void validate(const Pose& pose);

}  // namespace relief
