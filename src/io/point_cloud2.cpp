// sensor_msgs/PointCloud2 bytes as a PointCloudView (relief/io/point_cloud2.hpp).
#include "relief/io/point_cloud2.hpp"

#include <bit>

#include "io/scalar.hpp"
#include "relief/error.hpp"

namespace relief::io {

namespace {

std::size_t scalar_bytes(std::uint8_t datatype) { return datatype == kPointFieldFloat64 ? 8 : 4; }

// The x, y or z field, checked against the point it lies in.
const PointField2& coordinate(const PointCloud2Layout& cloud, const char* name) {
  const PointField2* found = nullptr;
  for (const PointField2& field : cloud.fields) {
    if (field.name != name) continue;
    if (found) throw Error(std::string("PointCloud2: field '") + name + "' appears twice");
    found = &field;
  }
  if (!found) throw Error(std::string("PointCloud2: no field '") + name + "' (x, y and z are needed)");
  if (found->datatype != kPointFieldFloat32 && found->datatype != kPointFieldFloat64)
    throw Error(std::string("PointCloud2: field '") + name + "' has datatype " + std::to_string(found->datatype) +
                "; x, y and z must be FLOAT32 (7) or FLOAT64 (8)");
  if (found->count != 1)
    throw Error(std::string("PointCloud2: field '") + name + "' has count " + std::to_string(found->count) +
                ", not 1");
  if (std::size_t(found->offset) + scalar_bytes(found->datatype) > cloud.point_step)
    throw Error(std::string("PointCloud2: field '") + name + "' at offset " + std::to_string(found->offset) +
                " lies past point_step " + std::to_string(cloud.point_step));
  return *found;
}

}  // namespace

PointCloudView point_cloud2_view(const PointCloud2Layout& cloud, std::vector<float>& scratch) {
  const PointField2& x = coordinate(cloud, "x");
  const PointField2& y = coordinate(cloud, "y");
  const PointField2& z = coordinate(cloud, "z");
  const std::size_t points = std::size_t(cloud.width) * cloud.height;
  if (std::size_t(cloud.row_step) < std::size_t(cloud.width) * cloud.point_step)
    throw Error("PointCloud2: row_step " + std::to_string(cloud.row_step) + " is less than width " +
                std::to_string(cloud.width) + " x point_step " + std::to_string(cloud.point_step));
  if (cloud.data_size < std::size_t(cloud.row_step) * cloud.height)
    throw Error("PointCloud2: " + std::to_string(cloud.data_size) + " bytes of data, but height " +
                std::to_string(cloud.height) + " x row_step " + std::to_string(cloud.row_step) + " need " +
                std::to_string(std::size_t(cloud.row_step) * cloud.height));
  if (points == 0) return {};

  const bool swap = cloud.is_bigendian != (std::endian::native == std::endian::big);
  const std::size_t size = scalar_bytes(x.datatype);
  const bool consecutive = y.datatype == x.datatype && z.datatype == x.datatype && y.offset == x.offset + size &&
                           z.offset == x.offset + 2 * size;
  const bool packed = cloud.height == 1 || cloud.row_step == std::size_t(cloud.width) * cloud.point_step;
  if (!swap && consecutive && packed)
    return {cloud.data + x.offset, points, cloud.point_step,
            x.datatype == kPointFieldFloat64 ? PointScalar::float64 : PointScalar::float32};

  // Rounded to float as PointCloudView rounds the doubles it reads in place.
  scratch.resize(3 * points);
  float* out = scratch.data();
  for (std::uint32_t row = 0; row < cloud.height; ++row)
    for (std::uint32_t col = 0; col < cloud.width; ++col) {
      const std::uint8_t* point = cloud.data + std::size_t(row) * cloud.row_step + std::size_t(col) * cloud.point_step;
      for (const PointField2* field : {&x, &y, &z})
        *out++ = to_float(decode_scalar(reinterpret_cast<const char*>(point + field->offset),
                                        field->datatype == kPointFieldFloat64 ? Scalar::f64 : Scalar::f32,
                                        cloud.is_bigendian));
    }
  return {scratch.data(), points, 3 * sizeof(float)};
}

}  // namespace relief::io
