// Cars, walls, poles, kerbs and hedges: the geometry the rays meet, the truth, and refused specs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "relief/error.hpp"
#include "relief/sim/lidar.hpp"

#include "sim/sim_test_support.hpp"

namespace relief::sim {
namespace {

constexpr double kPi = std::numbers::pi;
using test::ideal_model;
using test::point_of;
using test::sensor_at;

void expect_error_mentions(const SceneSpec& spec, const std::string& needle) {
  try {
    Scene scene(spec);
    FAIL() << "expected relief::Error mentioning '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// A default car at (6, 0) facing +x: body x 3.75..8.25, wheels' axles at x 4.5 and 7.5,
// y = +-0.79, the underbody 0.3 m up, the belt line at 1.02 m, the roof at 1.5 m.
SceneSpec one_car() {
  SceneSpec spec;
  CarSpec car;
  car.center = {6, 0};
  spec.cars.push_back(car);
  return spec;
}

TEST(Car, RaysPassUnderTheBodyBetweenTheWheels) {
  const Scene scene(one_car());
  const Scanner scanner(scene, ideal_model({0}, 16));
  // Below the underbody, midway between the wheels: nothing stops a level ray.
  EXPECT_FALSE(scanner.cast({0, 0, 0.15}, {1, 0, 0}).has_value());
  // In line with the wheels it meets the near wheel's tread, short of its axle at 4.5.
  const auto wheel = scanner.cast({0, 0.79, 0.15}, {1, 0, 0});
  ASSERT_TRUE(wheel.has_value());
  EXPECT_GT(wheel->point.x(), 4.5 - 0.34);
  EXPECT_LT(wheel->point.x(), 4.5 - 0.2);
  // Above the underbody the body's rear face.
  const auto body = scanner.cast({0, 0, 0.8}, {1, 0, 0});
  ASSERT_TRUE(body.has_value());
  EXPECT_NEAR(body->point.x(), 3.75, 1e-4);
  EXPECT_EQ(body->surface, Surface::obstacle);
  // From above: the cabin roof at the car's height, the bonnet at the belt line.
  EXPECT_NEAR(scanner.cast({5.8, 0, 5}, {0, 0, -1})->point.z(), 1.5, 1e-4);
  EXPECT_NEAR(scanner.cast({8.0, 0, 5}, {0, 0, -1})->point.z(), 1.02, 1e-4);
  // Under the car, straight down from below the body: the road.
  const auto road = scanner.cast({6, 0, 0.2}, {0, 0, -1});
  ASSERT_TRUE(road.has_value());
  EXPECT_EQ(road->surface, Surface::terrain);

  // A lidar 0.8 m up: beams 8.5-10 deg down pass under the rear edge of the body (0.3 m) and
  // reach the road beneath the car.
  const Scanner low(scene, ideal_model({-10, -9.5, -9, -8.5}, 4096));
  const Scan scan = low.scan(sensor_at(0, 0, 0.8), 0);
  int under = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p = point_of(scan, i);
    if (scan.surface[i] == Surface::terrain && p.x() > 3.8 && p.x() < 8.2 && std::abs(p.y()) < 0.6)
      ++under;
  }
  EXPECT_GT(under, 10);
}

TEST(Car, TruthIsItsOuterBoxOnTheGround) {
  SceneSpec spec = one_car();
  spec.ground.grade = 0.05;
  spec.cars[0].yaw = 2.0;  // normalised into [-pi/2, pi/2)
  const Scene scene(spec);
  ASSERT_EQ(scene.truth().positives.size(), 1u);
  const PositiveObstacle& truth = scene.truth().positives[0];
  EXPECT_DOUBLE_EQ(truth.length, 4.5);
  EXPECT_DOUBLE_EQ(truth.width, 1.8);
  EXPECT_DOUBLE_EQ(truth.height, 1.5);
  EXPECT_NEAR(truth.yaw, 2.0 - kPi, 1e-12);
  EXPECT_DOUBLE_EQ(truth.ground_height, scene.ground_height({6, 0}));
  EXPECT_NEAR(truth.center.z(), truth.ground_height + 0.75, 1e-12);
}

TEST(Street, WallsPolesAndKerbsAreSolidWithTheirTruth) {
  SceneSpec spec;
  spec.walls.push_back({{4, -2}, {4, 2}, 2.5, 0.2});  // across the path, face at x = 3.9
  spec.poles.push_back({{2, 3}, 0.1, 3.0});
  spec.curbs.push_back({{-2, -1.5}, {10, -1.5}, 0.13, 0.15});
  const Scene scene(spec);
  ASSERT_EQ(scene.truth().positives.size(), 3u);
  const Scanner scanner(scene, ideal_model({0}, 16));
  EXPECT_NEAR(scanner.cast({0, 0, 1.0}, {1, 0, 0})->point.x(), 3.9, 1e-4);
  EXPECT_NEAR(scanner.cast({4, 0, 9}, {0, 0, -1})->point.z(), 2.5, 1e-4);
  // The pole: 12 sides of circumradius 0.1, so its near side is 0.0966-0.1 m from the axis.
  const auto pole = scanner.cast({2, 0, 1.0}, {0, 1, 0});
  ASSERT_TRUE(pole.has_value());
  EXPECT_GT(pole->point.y(), 2.899);
  EXPECT_LT(pole->point.y(), 2.904);
  EXPECT_NEAR(scanner.cast({5, -1.5, 3}, {0, 0, -1})->point.z(), 0.13, 1e-4);
  const auto& wall = scene.truth().positives[0];
  EXPECT_DOUBLE_EQ(wall.length, 4);
  EXPECT_DOUBLE_EQ(wall.width, 0.2);
  EXPECT_NEAR(std::abs(wall.yaw), kPi / 2, 1e-12);
  const auto& post = scene.truth().positives[1];
  EXPECT_NEAR(post.length, 2 * 0.1 * std::cos(kPi / 12), 1e-9);
  EXPECT_DOUBLE_EQ(post.height, 3.0);
  const auto& kerb = scene.truth().positives[2];
  EXPECT_DOUBLE_EQ(kerb.length, 12);
  EXPECT_DOUBLE_EQ(kerb.height, 0.13);
}

TEST(Hedge, ReturnsSpreadInsideItsThicknessAndSomeRaysPassThrough) {
  SceneSpec spec;
  HedgeSpec hedge;  // x 4.6..5.4, 1.5 m tall, mean free path 0.25 m
  hedge.start = {5, -4};
  hedge.end = {5, 4};
  hedge.thickness = 0.8;
  hedge.height = 1.5;
  spec.hedges.push_back(hedge);
  spec.boxes.push_back({{8.5, 0}, 1.0, 12, 3.0, 0});  // a wall behind it, face at x = 8
  const Scene scene(spec);
  ASSERT_EQ(scene.truth().positives.size(), 2u);
  EXPECT_DOUBLE_EQ(scene.truth().positives[1].height, 1.5);

  const Scanner scanner(scene, ideal_model({-3, -1, 1, 3}, 2048));
  // cast() sees the hedge's outer envelope.
  const auto envelope = scanner.cast({0, 0, 0.8}, {1, 0, 0});
  ASSERT_TRUE(envelope.has_value());
  EXPECT_NEAR(envelope->distance, 4.6, 1e-9);

  const Scan scan = scanner.scan(sensor_at(0, 0, 0.8), 7, 2);
  std::vector<double> depths;
  int through = 0, rays_at_hedge = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p = point_of(scan, i) + Eigen::Vector3d(0, 0, 0.8);
    if (p.x() < 1 || std::abs(p.y()) > 0.8 * p.x() * 4.0 / 5.4 || p.z() > 1.4) continue;
    ++rays_at_hedge;
    if (p.x() > 7.9) {
      ++through;
      EXPECT_EQ(scan.surface[i], Surface::obstacle);
    } else {
      EXPECT_GE(p.x(), 4.6 - 1e-4);
      EXPECT_LE(p.x(), 5.4 + 1e-4);
      depths.push_back(p.x() - 4.6);
    }
  }
  ASSERT_GT(depths.size(), 500u);
  double mean = 0;
  for (double d : depths) mean += d / double(depths.size());
  double variance = 0;
  for (double d : depths) variance += (d - mean) * (d - mean) / double(depths.size());
  // An exponential of mean 0.25 m cut at 0.75 m has mean 0.21 m and sigma 0.18 m, plus the bumps.
  EXPECT_GT(mean, 0.15);
  EXPECT_LT(mean, 0.30);
  EXPECT_GT(std::sqrt(variance), 0.12);
  EXPECT_GT(*std::max_element(depths.begin(), depths.end()), 0.6);
  // e^-3 (5 %) of the rays get through 0.75 m of foliage; level rays pass the hedge squarely.
  EXPECT_GT(through, 0);
  EXPECT_LT(through, rays_at_hedge / 8);
  // The depths are drawn per frame, reproducibly.
  EXPECT_TRUE(scan.xyzi == scanner.scan(sensor_at(0, 0, 0.8), 7, 2).xyzi);
  EXPECT_FALSE(scan.xyzi == scanner.scan(sensor_at(0, 0, 0.8), 7, 3).xyzi);
}

TEST(Hedge, ADenseHedgeReturnsNearItsSurface) {
  SceneSpec spec;
  HedgeSpec hedge;
  hedge.start = {5, -4};
  hedge.end = {5, 4};
  hedge.mean_free_path = 0.02;
  hedge.surface_noise = 0;
  spec.hedges.push_back(hedge);
  const Scene scene(spec);
  const Scanner scanner(scene, ideal_model({0}, 1024));
  const Scan scan = scanner.scan(sensor_at(0, 0, 0.8), 1);
  int seen = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p = point_of(scan, i);
    if (p.x() < 1 || std::abs(p.y()) > 2) continue;
    ++seen;
    EXPECT_LT(p.x() - 4.6, 0.2) << "mean free path 2 cm";
  }
  EXPECT_GT(seen, 50);
}

TEST(Street, InvalidSpecsAreRefusedNamingTheField) {
  SceneSpec spec = one_car();
  spec.cars[0].clearance = 1.6;
  expect_error_mentions(spec, "cars[0].clearance");
  spec = one_car();
  spec.cars[0].wheel_radius = std::nan("");
  expect_error_mentions(spec, "cars[0].wheel_radius");
  spec = one_car();
  spec.cars[0].center.x() = 40;
  expect_error_mentions(spec, "cars[0] does not fit");
  spec = SceneSpec{};
  spec.walls.push_back({{1, 1}, {1, 1}, 2, 0.2});
  expect_error_mentions(spec, "walls[0].end");
  spec = SceneSpec{};
  spec.poles.push_back({{3, 0}, 0.6, 3});
  expect_error_mentions(spec, "poles[0].radius");
  spec = SceneSpec{};
  spec.curbs.push_back({{0, 2}, {5, 2}, 0.5, 0.15});
  expect_error_mentions(spec, "curbs[0].height");
  spec = SceneSpec{};
  spec.hedges.push_back({});
  spec.hedges[0].mean_free_path = 0;
  expect_error_mentions(spec, "hedges[0].mean_free_path");
  spec.hedges[0] = {};
  spec.hedges[0].surface_noise = -1;
  expect_error_mentions(spec, "hedges[0].surface_noise");
  spec = SceneSpec{};
  spec.pits.push_back({{5, 0}, 2, 2, 0.5, 0});
  spec.walls.push_back({{5, -3}, {5, 3}, 2, 0.2});
  expect_error_mentions(spec, "walls[0] stands in or over a hole");
}

}  // namespace
}  // namespace relief::sim
