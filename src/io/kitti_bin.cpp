// KITTI velodyne scans: a bare array of little-endian float32 x y z intensity, 16 bytes a point.
#include <algorithm>
#include <string>
#include <system_error>

#include "io/byte_reader.hpp"
#include "io/cloud_fields.hpp"
#include "io/file_bytes.hpp"
#include "io/io_error.hpp"
#include "io/scalar.hpp"
#include "relief/io/cloud_io.hpp"

namespace relief::io {

namespace {
constexpr std::size_t kitti_point_bytes = 4 * sizeof(float);
}

Cloud parse_kitti_bin(const std::string& bytes, const std::string& name, const ReadLimits& limits) {
  if (bytes.size() % kitti_point_bytes != 0)
    fail_at_byte(name, bytes.size() - bytes.size() % kitti_point_bytes,
                 "size " + std::to_string(bytes.size()) +
                     " bytes is not a multiple of 16 (float32 x y z intensity); truncated?");
  check_point_count(bytes.size() / kitti_point_bytes, limits, name);
  Cloud cloud;
  cloud.fields = {"x", "y", "z", "intensity"};
  cloud.data.resize(bytes.size() / sizeof(float));
  for (std::size_t i = 0; i < cloud.data.size(); ++i)
    cloud.data[i] =
        static_cast<float>(decode_scalar(bytes.data() + i * sizeof(float), Scalar::f32, false));
  return cloud;
}

Cloud read_kitti_bin(const std::filesystem::path& path, const ReadLimits& limits) {
  // The size alone gives the point count: refuse before reading the file into memory.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) check_point_count(size / kitti_point_bytes, limits, path.string());
  return parse_kitti_bin(read_file_bytes(path), path.string(), limits);
}

void write_kitti_bin(const std::filesystem::path& path, const Cloud& cloud) {
  check_writable(cloud, path.string());
  const auto it = std::find(cloud.fields.begin(), cloud.fields.end(), "intensity");
  const auto intensity = static_cast<std::size_t>(it - cloud.fields.begin());
  const bool has_intensity = it != cloud.fields.end();
  const std::size_t channels = cloud.channels();
  std::string out;
  out.reserve(cloud.size() * kitti_point_bytes);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float* p = cloud.data.data() + i * channels;
    for (int axis = 0; axis < 3; ++axis) append_little_endian(out, p[axis]);
    append_little_endian(out, has_intensity ? p[intensity] : 0.0f);
  }
  write_file_bytes(path, out);
}

}  // namespace relief::io
