// The mapping kernels (kernels/mapping.cl) against Mapper, the OpenMP twin: measurement update,
// fusion, free-space rays, movement update and recentring, on random scans.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <random>

#include "opencl_test_support.hpp"
#include "relief/mapper.hpp"

using namespace relief;
using namespace relief::test;

namespace {

// A random scan in the sensor frame: ground returns around z = -0.8 with noise, walls that pile
// many points into few cells, exact duplicates, and points that must be rejected (NaN, Inf,
// too near, too far, outside the map).
std::vector<Eigen::Vector4f> random_scan(std::mt19937& rng, std::size_t count) {
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::normal_distribution<float> noise(0.f, 0.02f);
  std::vector<Eigen::Vector4f> points;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  while (points.size() < count) {
    const float kind = 0.5f * (u(rng) + 1.f);
    Eigen::Vector4f p(0, 0, 0, 0.5f);
    if (kind < 0.6f) {  // ground, some of it in holes far below
      p.head<3>() << 11.f * u(rng), 11.f * u(rng), -0.8f + noise(rng) + (u(rng) > 0.9f ? -0.6f : 0.f);
    } else if (kind < 0.8f) {  // a wall: one column of cells, all heights
      p.head<3>() << 2.03f + 0.02f * u(rng), 1.5f + 0.3f * u(rng), -0.8f + 0.9f * (u(rng) + 1.f);
    } else if (kind < 0.9f) {  // boxes
      p.head<3>() << 4.f + 2.f * u(rng), -3.f + 1.f * u(rng), -0.3f + noise(rng);
    } else if (kind < 0.93f) {
      p.head<3>() << (u(rng) > 0 ? nan : inf), u(rng), u(rng);
    } else if (kind < 0.95f) {
      p.head<3>() << 0.1f * u(rng), 0.1f * u(rng), 0.1f * u(rng);  // nearer than min_range
    } else if (kind < 0.97f) {
      p.head<3>() << 30.f + 5.f * u(rng), 20.f * u(rng), -0.8f;  // outside the map
    } else {
      if (!points.empty()) {
        points.push_back(points[std::size_t(0.5f * (u(rng) + 1.f) * float(points.size() - 1))]);
        continue;
      }
    }
    points.push_back(p);
  }
  return points;
}

PointCloudView view(const std::vector<Eigen::Vector4f>& points) {
  return {points.data(), points.size(), sizeof(Eigen::Vector4f)};
}

Pose random_pose(std::mt19937& rng, Eigen::Vector2d xy, double stamp) {
  std::uniform_real_distribution<double> u(-1, 1);
  Pose pose = Pose::from_xyz_rpy(xy.x(), xy.y(), 0.8 + 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng), 3 * u(rng), stamp);
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 6; ++i) a(i, i) = (i < 3 ? 0.02 : 0.002) * (1.5 + u(rng));
  a(3, 4) = 0.0005 * u(rng);  // correlated roll and pitch
  pose.covariance = a * a.transpose();
  return pose;
}

void expect_same_maps(const ElevationMap& cpu, const ElevationMap& device) {
  ASSERT_EQ(cpu.size(), device.size());
  ASSERT_EQ(cpu.origin_index(), device.origin_index());
  EXPECT_LAYERS_NEAR(cpu.layer(Layer::height), device.layer(Layer::height), kHeightTolerance);
  EXPECT_LAYERS_NEAR(cpu.layer(Layer::variance), device.layer(Layer::variance), kVarianceTolerance);
  EXPECT_LAYERS_NEAR(cpu.layer(Layer::free_height), device.layer(Layer::free_height), kHeightTolerance);
  EXPECT_LAYERS_NEAR(cpu.layer(Layer::free_crossing), device.layer(Layer::free_crossing), kHeightTolerance);
  EXPECT_LAYERS_NEAR(cpu.layer(Layer::offset_x), device.layer(Layer::offset_x), kHeightTolerance);
  EXPECT_LAYERS_NEAR(cpu.layer(Layer::offset_y), device.layer(Layer::offset_y), kHeightTolerance);
  for (Layer layer : {Layer::moment_xx, Layer::moment_xy, Layer::moment_yy})
    EXPECT_LAYERS_NEAR(cpu.layer(layer), device.layer(layer), kHeightTolerance);
}

void expect_same_stats(const IntegrateStats& a, const IntegrateStats& b) {
  EXPECT_EQ(a.points_in, b.points_in);
  EXPECT_EQ(a.points_used, b.points_used);
  EXPECT_EQ(a.rejected_nonfinite, b.rejected_nonfinite);
  EXPECT_EQ(a.rejected_body, b.rejected_body);
  EXPECT_EQ(a.rejected_range, b.rejected_range);
  EXPECT_EQ(a.rejected_outside, b.rejected_outside);
  EXPECT_EQ(a.cells_fused, b.cells_fused);
  EXPECT_EQ(a.cells_reset, b.cells_reset);
  EXPECT_EQ(a.cells_ignored_below, b.cells_ignored_below);
  EXPECT_EQ(a.cells_seen_through, b.cells_seen_through);
  EXPECT_EQ(a.rays_traced, b.rays_traced);
  EXPECT_EQ(a.cells_cleared, b.cells_cleared);
}

Config mapping_config() {
  Config config;
  config.mapper.free_margin = 0.05;
  return config;
}

}  // namespace

TEST(OpenClMapping, RandomScansGiveTheCpuMapAndCounters) {
  const Config config = mapping_config();
  Mapper cpu(config);
  auto device = make_device_backend(config);
  std::mt19937 rng(11);
  // Forward, sideways, back (both signs of recentring), standing still, then a jump beyond
  // the map that clears it whole.
  const std::vector<Eigen::Vector2d> path = {{0, 0},     {0.43, 0.1}, {1.2, -0.35}, {1.2, -0.35},
                                             {0.5, -1.7}, {-0.8, 0.9}, {40.0, 3.0},  {40.3, 3.2}};
  for (std::size_t k = 0; k < path.size(); ++k) {
    SCOPED_TRACE("scan " + std::to_string(k));
    const Pose pose = random_pose(rng, path[k], 0.1 * double(k));
    const std::vector<Eigen::Vector4f> scan = random_scan(rng, 40000 + 3000 * k);
    const IntegrateStats a = cpu.integrate(view(scan), pose);
    const IntegrateStats b = device->integrate(view(scan), pose);
    expect_same_stats(a, b);
    expect_same_maps(cpu.map(), device->map());
    EXPECT_GT(a.cells_fused + a.cells_reset, 100);
  }
}

// Issue 15, item 11: heights are kept from the map's height origin, which follows the robot up
// in 1024 m steps; the device's map moves with it as the CPU's does, up to a million metres.
TEST(OpenClMapping, TheHeightOriginFollowsTheRobotUpAsOnTheCpu) {
  const Config config = mapping_config();
  Mapper cpu(config);
  auto device = make_device_backend(config);
  std::mt19937 rng(17);
  const std::vector<double> heights = {0.0, 900.0, 1500.0, 1500.02, 1e6, 1e6 + 0.03, 1e6 - 0.02};
  for (std::size_t k = 0; k < heights.size(); ++k) {
    SCOPED_TRACE("scan " + std::to_string(k));
    Pose pose = random_pose(rng, {0.1 * double(k), -0.05 * double(k)}, 0.1 * double(k));
    pose.T_world_sensor.translation().z() += heights[k];
    const std::vector<Eigen::Vector4f> scan = random_scan(rng, 30000);
    expect_same_stats(cpu.integrate(view(scan), pose), device->integrate(view(scan), pose));
    EXPECT_EQ(cpu.map().height_origin(), device->map().height_origin());
    expect_same_maps(cpu.map(), device->map());
  }
  EXPECT_EQ(cpu.map().height_origin(), 1000448.0);
}

// A box that stands for three scans and is gone in the next ones: the rays to the ground behind
// it see through its cells on both backends alike; returns inside robot.body are dropped alike.
TEST(OpenClMapping, SeeingThroughAndTheBodyBoxAsOnTheCpu) {
  Config config = mapping_config();
  config.robot.body = {-0.6, -0.4, -0.9, 0.6, 0.4, 0.1};
  Mapper cpu(config);
  auto device = make_device_backend(config);
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.f, 0.01f);
  std::int64_t seen_through = 0;
  for (int k = 0; k < 6; ++k) {
    SCOPED_TRACE("scan " + std::to_string(k));
    std::vector<Eigen::Vector4f> scan;
    for (int a = 0; a < 720; ++a)
      for (int r = 0; r < 24; ++r) {
        const double yaw = a * 2 * M_PI / 720, range = 1.5 + 0.3 * r;
        const bool in_box = k < 3 && std::abs(range * std::cos(yaw) - 4.0) < 0.5 && std::abs(range * std::sin(yaw)) < 0.5;
        scan.emplace_back(float(range * std::cos(yaw)), float(range * std::sin(yaw)), in_box ? -0.3f : -0.8f + noise(rng),
                          0.5f);
      }
    for (int b = 0; b < 50; ++b) scan.emplace_back(0.3f, 0.05f * float(b % 5), -0.5f, 0.5f);  // the robot's own body
    const Pose pose = Pose::from_xyz_rpy(0.05 * k, 0, 0.8, 0, 0, 0, 0.1 * k);
    const IntegrateStats a = cpu.integrate(view(scan), pose);
    const IntegrateStats b = device->integrate(view(scan), pose);
    expect_same_stats(a, b);
    expect_same_maps(cpu.map(), device->map());
    EXPECT_EQ(a.rejected_body, 50);
    seen_through += a.cells_seen_through;
  }
  EXPECT_GT(seen_through, 20) << "the box was seen through";
}

TEST(OpenClMapping, HeightsAndVariancesAreBitIdenticalToTheCpu) {
  // Not required by the tolerances, but what the kernels are written for: the same operations in
  // the same order. A difference here points at a reordered sum or a contracted multiply-add.
  const Config config = mapping_config();
  Mapper cpu(config);
  auto device = make_device_backend(config);
  if (!device->double_precision()) GTEST_SKIP() << "the device has no cl_khr_fp64";
  std::mt19937 rng(5);
  for (int k = 0; k < 3; ++k) {
    const Pose pose = random_pose(rng, {0.3 * k, -0.2 * k}, 0.1 * k);
    const std::vector<Eigen::Vector4f> scan = random_scan(rng, 30000);
    cpu.integrate(view(scan), pose);
    device->integrate(view(scan), pose);
  }
  for (Layer layer : {Layer::height, Layer::variance, Layer::free_height, Layer::free_crossing, Layer::offset_x,
                      Layer::offset_y, Layer::moment_xx, Layer::moment_xy, Layer::moment_yy}) {
    const std::vector<float> a = cpu.map().layer(layer), b = device->map().layer(layer);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) differ += !(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])));
    EXPECT_EQ(differ, 0u) << "layer " << int(layer);
  }
}

TEST(OpenClMapping, TheMapDoesNotDependOnThePointOrder) {
  const Config config = mapping_config();
  auto first = make_device_backend(config);
  auto second = make_device_backend(config);
  std::mt19937 rng(7);
  const Pose pose = random_pose(rng, {0.2, 0.1}, 0);
  std::vector<Eigen::Vector4f> scan = random_scan(rng, 50000);
  first->integrate(view(scan), pose);
  std::shuffle(scan.begin(), scan.end(), rng);
  second->integrate(view(scan), pose);
  for (Layer layer : {Layer::height, Layer::variance, Layer::free_height, Layer::free_crossing, Layer::offset_x,
                      Layer::offset_y, Layer::moment_xx, Layer::moment_xy, Layer::moment_yy}) {
    const std::vector<float> a = first->map().layer(layer), b = second->map().layer(layer);
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float))) << "layer " << int(layer);
  }
}

TEST(OpenClMapping, ACrowdedCellIsSortedAndFusedLikeTheCpu) {
  // Thousands of points in one cell take the heap-sort path of the bucket sort.
  const Config config = mapping_config();
  Mapper cpu(config);
  auto device = make_device_backend(config);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Eigen::Vector4f> scan;
  for (int i = 0; i < 5000; ++i) scan.emplace_back(1.01f + 0.08f * u(rng), 0.51f + 0.08f * u(rng), -0.8f + 0.5f * u(rng), 0);
  for (int i = 0; i < 40; ++i) scan.emplace_back(2.01f + 0.08f * u(rng), 0.51f + 0.08f * u(rng), -0.8f + 0.01f * u(rng), 0);
  const Pose pose = Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0);
  expect_same_stats(cpu.integrate(view(scan), pose), device->integrate(view(scan), pose));
  expect_same_maps(cpu.map(), device->map());
}

TEST(OpenClMapping, EmptyAndAllInvalidScansLeaveTheMapAsTheCpuDoes) {
  const Config config = mapping_config();
  Mapper cpu(config);
  auto device = make_device_backend(config);
  std::mt19937 rng(2);
  Pose pose = random_pose(rng, {0, 0}, 0);
  std::vector<Eigen::Vector4f> scan = random_scan(rng, 20000);
  cpu.integrate(view(scan), pose);
  device->integrate(view(scan), pose);
  pose = random_pose(rng, {0.35, 0}, 0.1);
  expect_same_stats(cpu.integrate(PointCloudView(), pose), device->integrate(PointCloudView(), pose));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector4f> bad(100, Eigen::Vector4f(nan, 0, 0, 0));
  pose = random_pose(rng, {0.7, 0}, 0.2);
  expect_same_stats(cpu.integrate(view(bad), pose), device->integrate(view(bad), pose));
  expect_same_maps(cpu.map(), device->map());
}

TEST(OpenClMapping, MovementUpdatePeriodAndInvalidPosesBehaveAsOnTheCpu) {
  Config config = mapping_config();
  config.mapper.movement_update_period = 0.25;
  Mapper cpu(config);
  auto device = make_device_backend(config);
  std::mt19937 rng(9);
  for (int k = 0; k < 6; ++k) {
    const Pose pose = random_pose(rng, {0.2 * k, 0.05 * k}, 0.1 * k);
    const std::vector<Eigen::Vector4f> scan = random_scan(rng, 10000);
    expect_same_stats(cpu.integrate(view(scan), pose), device->integrate(view(scan), pose));
  }
  expect_same_maps(cpu.map(), device->map());
  Pose back = random_pose(rng, {0, 0}, 0.0);  // back in time
  EXPECT_THROW(device->integrate(PointCloudView(), back), Error);
  Pose broken = random_pose(rng, {0, 0}, 1.0);
  broken.T_world_sensor.matrix()(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(device->integrate(PointCloudView(), broken), Error);
}

TEST(OpenClMapping, TheSinglePrecisionPathStaysCloseToTheCpu) {
  // The kernels as a device without cl_khr_fp64 runs them: float where the CPU uses double.
  const Config config = mapping_config();
  Mapper cpu(config);
  opencl::OpenClOptions options;
  options.force_fp32 = true;
  auto device = make_device_backend(config, options);
  EXPECT_FALSE(device->double_precision());
  std::mt19937 rng(13);
  for (int k = 0; k < 3; ++k) {
    const Pose pose = random_pose(rng, {0.3 * k, 0.1 * k}, 0.1 * k);
    const std::vector<Eigen::Vector4f> scan = random_scan(rng, 20000);
    const IntegrateStats a = cpu.integrate(view(scan), pose), b = device->integrate(view(scan), pose);
    EXPECT_EQ(a.points_used, b.points_used);
  }
  // Single precision: points within a few ulps of a cell border may change cell, so compare the
  // cells both know, with the fp32 tolerance of docs/opencl.md.
  const std::vector<float> a = cpu.map().layer(Layer::height), b = device->map().layer(Layer::height);
  std::size_t both = 0, close = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!std::isnan(a[i]) && !std::isnan(b[i])) {
      ++both;
      close += std::abs(a[i] - b[i]) <= 1e-3;
    }
  EXPECT_GT(both, 1000u);
  EXPECT_GE(double(close), 0.999 * double(both));
}
