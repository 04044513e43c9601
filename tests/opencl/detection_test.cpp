// The ground (kernels/ground.cl) and clustering (kernels/cluster.cl) kernels against their
// OpenMP twins, segment_ground and cluster_cells, on random layers.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "cluster/clustering.hpp"
#include "ground/ground_segmentation.hpp"
#include "opencl_test_support.hpp"

using namespace relief;
using namespace relief::test;

namespace {

constexpr int kSize = 200;  // the default 20 m map at 0.1 m

// Rolling, sloped terrain with boxes, pits, a blind zone and noise, as height layers.
FrameLayers random_terrain(std::mt19937& rng, const Eigen::Vector2i& origin) {
  std::uniform_real_distribution<double> u(-1, 1);
  FrameLayers f;
  f.grid = {kSize, 0.1, origin};
  const std::size_t cells = std::size_t(kSize) * kSize;
  f.height.assign(cells, NAN);
  f.free_height.assign(cells, NAN);
  f.variance.assign(cells, 1e-4f);  // the heights' noise below: σ 1 cm
  f.offset_x.assign(cells, 0.f);
  f.offset_y.assign(cells, 0.f);
  const double gx = 0.15 * u(rng), gy = 0.15 * u(rng), wave = 0.3 * std::abs(u(rng)), base = 2 * u(rng);
  struct Rect {
    Eigen::Vector2d c;
    double hx, hy, dz;
  };
  std::vector<Rect> rects;
  const Eigen::Vector2d centre = f.grid.center(kSize / 2, kSize / 2);
  for (int k = 0; k < 14; ++k)
    rects.push_back({centre + Eigen::Vector2d(9 * u(rng), 9 * u(rng)), 0.2 + 0.6 * std::abs(u(rng)),
                     0.2 + 0.6 * std::abs(u(rng)), k % 3 == 2 ? -0.5 : 0.15 + 0.8 * std::abs(u(rng))});
  std::normal_distribution<double> noise(0, 0.01);
  const double blind = 1.5 + std::abs(u(rng));
  for (int iy = 0; iy < kSize; ++iy)
    for (int ix = 0; ix < kSize; ++ix) {
      const Eigen::Vector2d c = f.grid.center(ix, iy);
      const Eigen::Vector2d d = c - centre;
      if (d.norm() < blind || u(rng) > 0.85) continue;  // blind zone, sparse returns
      double z = base + gx * d.x() + gy * d.y() + wave * std::sin(0.7 * d.x()) * std::cos(0.5 * d.y()) + noise(rng);
      for (const Rect& r : rects)
        if (std::abs(c.x() - r.c.x()) < r.hx && std::abs(c.y() - r.c.y()) < r.hy) z += r.dz;
      f.height[f.grid.index(ix, iy)] = float(z);
    }
  return f;
}

}  // namespace

TEST(OpenClGround, RandomTerrainsGiveTheCpuGroundAndClasses) {
  Config config;
  auto device = make_device_backend(config);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<GroundConfig> configs(4);
  configs[1].tile_size = 0.5;
  configs[1].n_lpr = 7;
  configs[2].tile_size = 1.7;  // tiles that do not divide the map
  configs[2].n_iter = 5;
  configs[2].min_support = 20;
  configs[3].max_grade = 0.5;
  configs[3].th_dist = 0.1;
  int above = 0, below = 0, ground = 0;
  double worst = 0;
  for (int trial = 0; trial < 12; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Eigen::Vector2i origin(-100 + int(40 * u(rng)), -100 + int(40 * u(rng)));
    FrameLayers cpu = random_terrain(rng, origin);
    const Eigen::Vector2d robot = cpu.grid.center(kSize / 2, kSize / 2) +
                                  (trial == 11 ? Eigen::Vector2d(30, -4) : Eigen::Vector2d(3 * u(rng), 3 * u(rng)));
    const GroundPrior prior{robot, 2 * u(rng), Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 1).normalized()};
    const GroundConfig& gc = configs[std::size_t(trial) % configs.size()];
    FrameLayers dev = cpu;
    device->upload_frame(dev);
    device->segment_ground(gc, 3.0, prior, dev);
    cpu.ground.resize(cpu.height.size());
    cpu.cls.resize(cpu.height.size());
    segment_ground(gc, cpu.grid, cpu.height.data(), cpu.variance.data(), 3.0, prior, cpu.ground.data(), cpu.cls.data());
    EXPECT_LAYERS_NEAR(cpu.ground, dev.ground, kHeightTolerance);
    worst = std::max(worst, compare_layers(cpu.ground, dev.ground, 0).worst);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < cpu.cls.size(); ++i) {
      differ += cpu.cls[i] != dev.cls[i];
      above += cpu.cls[i] == CellClass::above;
      below += cpu.cls[i] == CellClass::below;
      ground += cpu.cls[i] == CellClass::ground;
    }
    EXPECT_EQ(differ, 0u);
  }
  std::cout << "worst ground difference " << worst << " m\n";
  // Not required by the tolerance, but what the kernels are written for: the tiles' candidates,
  // seeds and fits are the CPU's own code (kernels/ground_seed.cl, ground_fit.cl), the blend the
  // same operations in the same order.
  if (device->double_precision()) {
    EXPECT_EQ(worst, 0.0) << "the ground is not bit-identical to the CPU's";
  }
  // The scenes exercise every class.
  EXPECT_GT(above, 1000);
  EXPECT_GT(below, 100);
  EXPECT_GT(ground, 10000);
}

TEST(OpenClGround, AFlatFloorWithoutSupportKeepsTheRobotPlane) {
  Config config;
  auto device = make_device_backend(config);
  FrameLayers f;
  f.grid = {kSize, 0.1, {-100, -100}};
  const std::size_t cells = std::size_t(kSize) * kSize;
  f.height.assign(cells, NAN);  // nothing seen: every tile takes the prediction
  f.free_height = f.offset_x = f.offset_y = f.height;
  f.variance.assign(cells, 1e-4f);
  const GroundPrior prior{{0.05, 0.05}, -0.3, Eigen::Vector3d(0.05, 0, 1).normalized()};
  FrameLayers cpu = f;
  device->upload_frame(f);
  device->segment_ground(GroundConfig{}, 3.0, prior, f);
  cpu.ground.resize(cells);
  cpu.cls.resize(cells);
  segment_ground(GroundConfig{}, cpu.grid, cpu.height.data(), cpu.variance.data(), 3.0, prior, cpu.ground.data(),
                 cpu.cls.data());
  EXPECT_LAYERS_NEAR(cpu.ground, f.ground, kHeightTolerance);
  EXPECT_EQ(cpu.cls, f.cls);
}

TEST(OpenClCluster, RandomCellsGiveTheCpuLabelsAndRoots) {
  Config config;
  auto device = make_device_backend(config);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  const Grid grid{kSize, 0.1, {-100, -100}};
  int kept_total = 0;
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const double density = 0.05 + 0.5 * u(rng);
    ClusterConfig cc;
    cc.radius = std::vector<double>{0.1, 0.15, 0.25, 0.35, 0.5}[std::size_t(trial) % 5];
    cc.min_cells = 1 + trial % 4;
    FrameLayers f;
    f.grid = grid;
    f.cls.resize(std::size_t(kSize) * kSize);
    // Blobs on a sparse background: long chains, rings and isolated cells.
    for (std::size_t i = 0; i < f.cls.size(); ++i) {
      const int ix = int(i) % kSize, iy = int(i) / kSize;
      const bool blob = std::sin(0.21 * ix) * std::cos(0.17 * iy) > 0.6;
      const double p = blob ? 0.9 : density * 0.3;
      f.cls[i] = u(rng) < p ? CellClass::above : (u(rng) < 0.5 ? CellClass::ground : CellClass::unknown);
    }
    device->upload_frame(f);
    std::vector<std::int32_t> label_dev, label_cpu;
    const std::vector<std::int32_t> roots_dev = device->cluster_above(f, cc, label_dev);
    std::vector<std::uint8_t> member(f.cls.size());
    for (std::size_t i = 0; i < member.size(); ++i) member[i] = f.cls[i] == CellClass::above;
    const std::vector<std::int32_t> roots_cpu = cluster_cells(grid, member, cc.radius, cc.min_cells, label_cpu);
    EXPECT_EQ(label_cpu, label_dev);
    EXPECT_EQ(roots_cpu, roots_dev);
    kept_total += int(roots_cpu.size());
  }
  EXPECT_GT(kept_total, 100);
}
