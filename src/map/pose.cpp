#include "relief/pose.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "relief/error.hpp"

namespace relief {

Pose Pose::from_xyz_rpy(double x, double y, double z, double roll, double pitch, double yaw,
                        double stamp) {
  Pose pose;
  pose.T_world_sensor.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
  pose.T_world_sensor.translation() = Eigen::Vector3d(x, y, z);
  pose.stamp = stamp;
  return pose;
}

void validate(const Pose& pose) {
  const Eigen::Matrix4d& m = pose.T_world_sensor.matrix();
  if (!m.allFinite()) throw Error("pose: T_world_sensor has a NaN or Inf entry");
  if (!std::isfinite(pose.stamp)) throw Error("pose: stamp is not finite");
  const Eigen::Matrix3d r = pose.T_world_sensor.linear();
  const double orthonormality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality > 1e-4 || r.determinant() < 0) {
    std::ostringstream s;
    s << "pose: rotation is not orthonormal (max |R^T R - I| = " << orthonormality
      << ", det = " << r.determinant() << ")";
    throw Error(s.str());
  }
  const auto& c = pose.covariance;
  if (!c.allFinite()) throw Error("pose: covariance has a NaN or Inf entry");
  if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + c.cwiseAbs().maxCoeff()))
    throw Error("pose: covariance is not symmetric");
  const double min_eigen = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(
                               c, Eigen::EigenvaluesOnly)
                               .eigenvalues()
                               .minCoeff();
  if (min_eigen < -1e-12 * (1.0 + c.cwiseAbs().maxCoeff())) {
    std::ostringstream s;
    s << "pose: covariance is not positive semi-definite (smallest eigenvalue " << min_eigen << ")";
    throw Error(s.str());
  }
}

}  // namespace relief
