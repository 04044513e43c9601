#pragma once
// Zero-copy, strided view of xyz points (REP-103: metres, sensor frame).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include <Eigen/Core>

#include "relief/error.hpp"

namespace relief {

// How the three coordinates of a point are stored.
enum class PointScalar : std::uint8_t { float32 = 0, float64 = 1 };

// A view of `count` points whose x y z are three consecutive floats (or doubles) starting at
// `data`, one point every `stride` bytes. Works on PCL PointXYZ (stride 16), PointXYZI (32),
// KITTI .bin (16), ROS PointCloud2 (point_step, with data pointing at the x field; FLOAT32 or
// FLOAT64) and numpy rows. Never owns or copies. Double coordinates are rounded to float as they
// are read: the map works in float (relative to its origin), so a float64 cloud gives exactly
// what the same cloud rounded to float32 gives.
class PointCloudView {
 public:
  PointCloudView() = default;
  // Throws relief::Error when the stride is smaller than one point's x y z or data is null with
  // count > 0.
  PointCloudView(const void* data, std::size_t count, std::size_t stride_bytes,
                 PointScalar scalar = PointScalar::float32)
      : data_(static_cast<const std::byte*>(data)), count_(count), stride_(stride_bytes), scalar_(scalar) {
    const std::size_t xyz_bytes = scalar == PointScalar::float64 ? 3 * sizeof(double) : 3 * sizeof(float);
    if (stride_bytes < xyz_bytes)
      throw Error("PointCloudView: stride " + std::to_string(stride_bytes) + " bytes is smaller than the " +
                  std::to_string(xyz_bytes) + " bytes of x y z");
    if (data == nullptr && count > 0) throw Error("PointCloudView: null data with count > 0");
  }

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  std::size_t stride() const { return stride_; }
  PointScalar scalar() const { return scalar_; }
  const void* data() const { return data_; }

  // The i-th point. memcpy keeps unaligned strides (ROS point_step) well-defined.
  Eigen::Vector3f operator[](std::size_t i) const {
    const std::byte* point = data_ + i * stride_;
    if (scalar_ == PointScalar::float64) {
      double xyz[3];
      std::memcpy(xyz, point, sizeof(xyz));
      return {float(xyz[0]), float(xyz[1]), float(xyz[2])};
    }
    float xyz[3];
    std::memcpy(xyz, point, sizeof(xyz));
    return {xyz[0], xyz[1], xyz[2]};
  }

 private:
  const std::byte* data_ = nullptr;
  std::size_t count_ = 0;
  std::size_t stride_ = 3 * sizeof(float);
  PointScalar scalar_ = PointScalar::float32;
};

}  // namespace relief
