// libFuzzer target: relief::io::point_cloud2_view must turn any PointCloud2 layout (as a network
// message could carry it) into a view whose every point lies inside the message's bytes, or a
// relief::Error. The input's first 32 bytes are the header fields, the rest the data.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "relief/error.hpp"
#include "relief/io/point_cloud2.hpp"

namespace {
std::uint32_t take32(const std::uint8_t*& p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  p += 4;
  return v;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 32) return 0;
  const std::uint8_t* p = data;
  relief::io::PointCloud2Layout cloud;
  // Small dimensions, so that a valid layout's points fit the input and are all read below.
  cloud.width = take32(p) % 4096;
  cloud.height = take32(p) % 64;
  cloud.point_step = take32(p) % 256;
  cloud.row_step = take32(p) % 65536;
  const std::uint32_t flags = take32(p);
  cloud.is_bigendian = flags & 1;
  const char* names[] = {"x", "y", "z", "x"};
  const std::uint32_t fields = 3 + ((flags >> 1) & 1);  // sometimes a repeated x
  for (std::uint32_t f = 0; f < fields; ++f) {
    const std::uint8_t offset = p[0], datatype = std::uint8_t(p[1] % 10), count = std::uint8_t(p[2] % 3);
    p += 3;
    cloud.fields.push_back({names[f], offset, datatype, count});
  }
  p = data + 32;
  // The data in a buffer of its own size, so that AddressSanitizer sees a read past its end.
  const std::vector<std::uint8_t> bytes(p, data + size);
  cloud.data = bytes.data();
  cloud.data_size = bytes.size();
  std::vector<float> scratch;
  try {
    const relief::PointCloudView view = relief::io::point_cloud2_view(cloud, scratch);
    volatile float sum = 0;
    for (std::size_t i = 0; i < view.size(); ++i) sum = sum + view[i].x() + view[i].z();
  } catch (const relief::Error&) {
  }
  return 0;
}
