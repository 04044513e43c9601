#pragma once
// Zero-copy, strided view of float xyz points (REP-103: metres, sensor frame).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <Eigen/Core>

#include "relief/error.hpp"

namespace relief {

// A view of `count` points whose x y z are three consecutive floats starting at `data`, one point
// every `stride` bytes. Works on PCL PointXYZ (stride 16), PointXYZI (32), KITTI .bin (16) and
// ROS PointCloud2 (point_step, with data pointing at the x field). Never owns or copies.
class PointCloudView {
 public:
  PointCloudView() = default;
  // Throws relief::Error when stride < 12 or data is null with count > 0.
  PointCloudView(const void* data, std::size_t count, std::size_t stride_bytes)
      : data_(static_cast<const std::byte*>(data)), count_(count), stride_(stride_bytes) {
    if (stride_bytes < 3 * sizeof(float))
      throw Error("PointCloudView: stride " + std::to_string(stride_bytes) +
                  " bytes is smaller than the 12 bytes of x y z");
    if (data == nullptr && count > 0) throw Error("PointCloudView: null data with count > 0");
  }

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  std::size_t stride() const { return stride_; }

  // The i-th point. memcpy keeps unaligned strides (ROS point_step) well-defined.
  Eigen::Vector3f operator[](std::size_t i) const {
    float xyz[3];
    std::memcpy(xyz, data_ + i * stride_, sizeof(xyz));
    return {xyz[0], xyz[1], xyz[2]};
  }

 private:
  const std::byte* data_ = nullptr;
  std::size_t count_ = 0;
  std::size_t stride_ = 3 * sizeof(float);
};

}  // namespace relief
