// The box kernels (kernels/boxes.cl) against fit_positive_obstacles, the OpenMP twin, on random
// rotated boxes rasterised the way the mapper leaves them.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "cluster/clustering.hpp"
#include "opencl_test_support.hpp"
#include "pipeline/stages.hpp"

using namespace relief;
using namespace relief::test;

namespace {

constexpr int kSize = 200;

void expect_same_boxes(const std::vector<PositiveObstacle>& cpu, const std::vector<PositiveObstacle>& dev) {
  ASSERT_EQ(cpu.size(), dev.size());
  for (std::size_t k = 0; k < cpu.size(); ++k) {
    SCOPED_TRACE("box " + std::to_string(k));
    const PositiveObstacle &a = cpu[k], &b = dev[k];
    EXPECT_EQ(a.cells, b.cells);
    EXPECT_NEAR(a.center.x(), b.center.x(), kBoxTolerance);
    EXPECT_NEAR(a.center.y(), b.center.y(), kBoxTolerance);
    EXPECT_NEAR(a.center.z(), b.center.z(), kBoxTolerance);
    EXPECT_NEAR(a.length, b.length, kBoxTolerance);
    EXPECT_NEAR(a.width, b.width, kBoxTolerance);
    EXPECT_NEAR(a.height, b.height, kBoxTolerance);
    EXPECT_NEAR(a.yaw, b.yaw, kBoxTolerance);
    EXPECT_NEAR(a.ground_height, b.ground_height, kBoxTolerance);
    for (std::size_t c = 0; c < 4; ++c) EXPECT_LE((a.footprint[c] - b.footprint[c]).norm(), kBoxTolerance) << c;
  }
}

}  // namespace

TEST(OpenClBoxes, RandomRotatedBoxesGiveTheCpuBoxes) {
  Config config;
  auto device = make_device_backend(config);
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-1, 1);
  std::size_t boxes_seen = 0;
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    FrameLayers f;
    f.grid = {kSize, 0.1, {-100 + trial * 7, -100 - trial * 3}};
    const std::size_t cells = std::size_t(kSize) * kSize;
    f.height.assign(cells, NAN);
    f.free_height.assign(cells, NAN);
    f.offset_x.assign(cells, NAN);
    f.offset_y.assign(cells, NAN);
    f.ground.resize(cells);
    f.cls.assign(cells, CellClass::unknown);
    const double gx = 0.1 * u(rng), gy = 0.1 * u(rng);
    for (std::size_t i = 0; i < cells; ++i) {
      const Eigen::Vector2d c = f.grid.center(int(i));
      f.ground[i] = float(gx * c.x() + gy * c.y());
      if (u(rng) > -0.6) {
        f.height[i] = f.ground[i] + float(0.01 * u(rng));
        f.cls[i] = CellClass::ground;
        f.offset_x[i] = f.offset_y[i] = 0.f;
      }
    }
    const Eigen::Vector2d mid = f.grid.center(kSize / 2, kSize / 2);
    for (int b = 0; b < 12; ++b) {
      // Axis-aligned ones too (yaw 0 and pi/2 exactly), and tiny ones of a cell or two.
      const double yaw = b % 4 == 0 ? 0.0 : b % 4 == 1 ? std::numbers::pi / 2 : std::numbers::pi * u(rng);
      const double length = b == 11 ? 0.07 : 0.3 + 1.2 * std::abs(u(rng));
      const double width = b == 11 ? 0.05 : 0.2 + 0.8 * std::abs(u(rng));
      const double top = 0.2 + std::abs(u(rng));
      const Eigen::Vector2d centre = mid + Eigen::Vector2d(8 * u(rng), 8 * u(rng));
      const Eigen::Vector2d e(std::cos(yaw), std::sin(yaw)), n(-e.y(), e.x());
      for (int iy = 0; iy < kSize; ++iy)
        for (int ix = 0; ix < kSize; ++ix) {
          const Eigen::Vector2d c = f.grid.center(ix, iy);
          if ((c - centre).norm() > length + width) continue;
          Eigen::Vector2d sum = Eigen::Vector2d::Zero();
          int inside = 0;
          for (int a = 0; a < 10; ++a)
            for (int s = 0; s < 10; ++s) {
              const Eigen::Vector2d p = c + Eigen::Vector2d((a + 0.5) / 10 - 0.5, (s + 0.5) / 10 - 0.5) * 0.1;
              if (std::abs((p - centre).dot(e)) <= length / 2 && std::abs((p - centre).dot(n)) <= width / 2) {
                sum += p - c;
                ++inside;
              }
            }
          if (!inside) continue;
          const std::size_t i = std::size_t(f.grid.index(ix, iy));
          f.height[i] = f.ground[i] + float(top + 0.01 * u(rng));
          f.cls[i] = CellClass::above;
          const bool lost = u(rng) > 0.9;  // a cell without offsets
          f.offset_x[i] = lost ? NAN : float(sum.x() / inside);
          f.offset_y[i] = lost ? NAN : float(sum.y() / inside);
        }
    }
    std::vector<std::uint8_t> member(cells);
    for (std::size_t i = 0; i < cells; ++i) member[i] = f.cls[i] == CellClass::above;
    std::vector<std::int32_t> label;
    const std::vector<std::int32_t> roots = cluster_cells(f.grid, member, 0.25, 1, label);
    device->upload_frame(f);
    const std::vector<PositiveObstacle> cpu = fit_positive_obstacles(f, label, roots);
    const std::vector<PositiveObstacle> dev = device->fit_positive(f, label, roots);
    expect_same_boxes(cpu, dev);
    boxes_seen += cpu.size();
  }
  EXPECT_GT(boxes_seen, 40u);
}

TEST(OpenClBoxes, NoClustersNoBoxes) {
  Config config;
  auto device = make_device_backend(config);
  FrameLayers f;
  f.grid = {kSize, 0.1, {-100, -100}};
  EXPECT_TRUE(device->fit_positive(f, {}, {}).empty());
}
