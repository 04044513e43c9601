#pragma once
// Shared by the libFuzzer targets: what every successful parse must guarantee. A violation
// traps, which libFuzzer reports as a crash with the input that caused it.
#include <cstddef>
#include <cstdint>
#include <string>

#include "relief/io/cloud_io.hpp"

namespace relief::io::fuzz {

inline std::string as_string(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline void check_cloud(const Cloud& cloud) {
  const auto& f = cloud.fields;
  if (f.size() < 3 || f[0] != "x" || f[1] != "y" || f[2] != "z") __builtin_trap();
  if (cloud.data.size() % f.size() != 0) __builtin_trap();
  // Touch the last point through the public view so that AddressSanitizer checks the extent.
  const PointCloudView view = cloud.view();
  if (!view.empty()) {
    volatile float last_x = view[view.size() - 1].x();
    (void)last_x;
  }
}

}  // namespace relief::io::fuzz
