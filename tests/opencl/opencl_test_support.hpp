#pragma once
// Shared by the OpenCL backend's tests: the backend on the device RELIEF_OPENCL_DEVICE names (PoCL
// in CI), and comparisons against the OpenMP twin with the tolerances of docs/opencl.md.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "backend/opencl/opencl_backend.hpp"

namespace relief::test {

// Tolerances of the parity tests (docs/opencl.md).
inline constexpr double kHeightTolerance = 1e-5;    // m: height, free_height, offsets, ground
inline constexpr double kVarianceTolerance = 1e-6;  // m^2
inline constexpr double kBoxTolerance = 1e-4;       // m and rad

// The OpenCL backend on the default device. There is no skip: a build with OpenCL that finds no
// device fails these tests, as CI must see.
inline std::unique_ptr<opencl::OpenClBackend> make_device_backend(const Config& config,
                                                                  opencl::OpenClOptions options = {}) {
  return std::make_unique<opencl::OpenClBackend>(config, options);
}

// Both NaN, or within `tolerance`.
inline bool same_value(double a, double b, double tolerance) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= tolerance;
}

// Index of the first cell where the layers differ beyond `tolerance`, and how many differ.
struct LayerDiff {
  std::size_t mismatches = 0;
  std::size_t first = 0;
  double worst = 0;  // largest difference among cells known to both
};
inline LayerDiff compare_layers(const std::vector<float>& a, const std::vector<float>& b, double tolerance) {
  LayerDiff d;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (!std::isnan(a[i]) && !std::isnan(b[i])) d.worst = std::max(d.worst, double(std::abs(a[i] - b[i])));
    if (!same_value(a[i], b[i], tolerance)) {
      if (d.mismatches++ == 0) d.first = i;
    }
  }
  if (a.size() != b.size()) d.mismatches += std::max(a.size(), b.size()) - std::min(a.size(), b.size());
  return d;
}

#define EXPECT_LAYERS_NEAR(a, b, tolerance)                                                           \
  do {                                                                                               \
    const ::relief::test::LayerDiff diff_ = ::relief::test::compare_layers((a), (b), (tolerance));   \
    EXPECT_EQ(diff_.mismatches, 0u) << #a << " vs " << #b << ": first at cell " << diff_.first << " (" \
                                    << (a)[diff_.first] << " vs " << (b)[diff_.first]                \
                                    << "), worst difference " << diff_.worst;                        \
  } while (0)

}  // namespace relief::test
