#pragma once
// The points of a ROS sensor_msgs/PointCloud2 (the same layout in ROS 1 and ROS 2) as a
// PointCloudView, without ROS: an adapter copies the message's header fields into a
// PointCloud2Layout and points `data` at its bytes. Part of relief::io.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "relief/point_cloud.hpp"

namespace relief::io {

// sensor_msgs/PointField: datatype is one of its constants (INT8 = 1 ... FLOAT32 = 7, FLOAT64 = 8).
struct PointField2 {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};
inline constexpr std::uint8_t kPointFieldFloat32 = 7;
inline constexpr std::uint8_t kPointFieldFloat64 = 8;

struct PointCloud2Layout {
  std::uint32_t height = 1, width = 0;  // height 1: an unordered cloud
  std::vector<PointField2> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;  // bytes per point, per row
  const std::uint8_t* data = nullptr;
  std::size_t data_size = 0;  // bytes at data
};

// The cloud's x y z, read in place when they are three consecutive FLOAT32 (or FLOAT64) fields in
// this machine's byte order and the rows are packed or the cloud is one row; otherwise (the other
// byte order, separate or mixed fields, rows padded past width * point_step) decoded into
// `scratch`, whose storage the view then points at. Points that are not finite (is_dense false:
// NaN where a beam had no return) stay in the view; the mapper counts and drops them. Throws
// relief::Error naming the problem: x, y or z missing, repeated, not FLOAT32/FLOAT64, with a count
// other than 1 or lying past point_step; row_step < width * point_step; fewer bytes than
// height * row_step.
PointCloudView point_cloud2_view(const PointCloud2Layout& cloud, std::vector<float>& scratch);

}  // namespace relief::io
