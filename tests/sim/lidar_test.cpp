// The ray caster against geometry whose answer is known, the noise model against its
// parameters, and determinism.
#include "relief/sim/lidar.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "relief/error.hpp"

#include "sim/sim_test_support.hpp"

namespace relief::sim {
namespace {

constexpr double kPi = std::numbers::pi;
using test::ideal_model;
using test::point_of;
using test::sensor_at;

double range_of(const Scan& scan, std::size_t i) { return test::point_of(scan, i).norm(); }

TEST(Lidar, RayStraightDownHitsFlatGroundAtTheSensorHeight) {
  const Scene scene = Scene::preset("flat");
  const Scanner scanner(scene, ideal_model({-90}, 37));  // 37: a partial last packet
  const auto hit = scanner.cast({1.3, -2.1, 0.8}, {0, 0, -1});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 0.8, 1e-6);
  EXPECT_EQ(hit->surface, Surface::terrain);
  EXPECT_NEAR(hit->normal.z(), 1.0, 1e-9);

  const Scan scan = scanner.scan(sensor_at(1.3, -2.1, 0.8), 0);
  ASSERT_EQ(scan.size(), 37u);  // every column, including the masked-off tail of the packet
  for (std::size_t i = 0; i < scan.size(); ++i) {
    EXPECT_NEAR(range_of(scan, i), 0.8, 1e-5);
    EXPECT_NEAR(scan.xyzi[4 * i + 2], -0.8, 1e-5);
    EXPECT_EQ(scan.column[i], i);
  }
}

TEST(Lidar, HorizontalRayHitsTheBoxFaceWhereTheSceneSaysIt_sAt) {
  SceneSpec spec;
  spec.boxes.push_back({{5, 0}, 1.0, 0.8, 0.6, 0});        // near face at x = 4.5
  spec.boxes.push_back({{0, 6}, 1.2, 0.6, 0.6, kPi / 6});  // yawed 30 degrees
  const Scene scene(spec);
  const Scanner scanner(scene, ideal_model({0}, 16));
  const auto hit = scanner.cast({0, 0, 0.3}, {1, 0, 0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->point.x(), 4.5, 1e-4);
  EXPECT_NEAR(hit->distance, 4.5, 1e-4);
  EXPECT_EQ(hit->surface, Surface::obstacle);
  EXPECT_NEAR(hit->normal.x(), -1, 1e-6);
  // The top of the box is at its height above the ground.
  const auto top = scanner.cast({5, 0, 3}, {0, 0, -1});
  ASSERT_TRUE(top.has_value());
  EXPECT_NEAR(top->point.z(), 0.6, 1e-5);

  // The yawed box: a ray along +y hits its footprint edge where the truth's corners put it.
  const PositiveObstacle& box = scene.truth().positives[1];
  const auto side = scanner.cast({0, 0, 0.3}, {0, 1, 0});
  ASSERT_TRUE(side.has_value());
  double expected = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {  // the footprint edge crossing the y axis
    const Eigen::Vector2d a = box.footprint[i], b = box.footprint[(i + 1) % 4];
    if ((a.x() < 0) == (b.x() < 0)) continue;
    expected = std::min(expected, a.y() + (b.y() - a.y()) * (0 - a.x()) / (b.x() - a.x()));
  }
  EXPECT_NEAR(side->distance, expected, 1e-4);
}

TEST(Lidar, PointCountsAndRangesPerBeamMatchFlatGround) {
  const double h = 0.8;
  const std::vector<double> elevations = {-45, -20, -5, -1.2, 0, 3, 15};
  const int columns = 720;
  const Scene scene = Scene::preset("flat");
  const Scanner scanner(scene, ideal_model(elevations, columns));
  const Scan scan = scanner.scan(sensor_at(0.5, 0.25, h), 0);
  const double half = scene.spec().ground.extent / 2;

  std::vector<int> count(elevations.size(), 0);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double alpha = -elevations[scan.ring[i]] * kPi / 180;
    ASSERT_GT(alpha, 0) << "a beam at or above the horizon hit the empty flat ground";
    EXPECT_NEAR(range_of(scan, i), h / std::sin(alpha), 2e-5 * h / std::sin(alpha) + 1e-5);
    ++count[scan.ring[i]];
  }
  for (std::size_t ring = 0; ring < elevations.size(); ++ring) {
    int expected = 0;
    if (elevations[ring] < 0) {  // a downward beam hits wherever its ground point is on the ground
      const double reach = h / std::tan(-elevations[ring] * kPi / 180);
      for (int c = 0; c < columns; ++c) {
        const double azimuth = 2 * kPi * c / columns;
        const Eigen::Vector2d p(0.5 + reach * std::cos(azimuth), 0.25 + reach * std::sin(azimuth));
        expected += std::abs(p.x()) < half && std::abs(p.y()) < half;
      }
    }
    EXPECT_EQ(count[ring], expected) << "ring " << ring << " at " << elevations[ring] << " deg";
  }
  EXPECT_EQ(count[0], columns);
  EXPECT_GT(count[3], 0);
  EXPECT_LT(count[3], columns);  // the 38 m reach of the -1.2 deg beam leaves the ground sometimes
}

TEST(Lidar, RangeNoiseHasTheConfiguredSigma) {
  LidarModel model = ideal_model({-30, -15}, 4096);
  model.range_sigma = 0.05;
  const Scene scene = Scene::preset("flat");
  const Scanner scanner(scene, model);
  const Scan scan = scanner.scan(sensor_at(0, 0, 1.0), 11);
  ASSERT_EQ(scan.size(), 2u * 4096);
  double sum = 0, sum_sq = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double truth = 1.0 / std::sin(-model.elevations_deg[scan.ring[i]] * kPi / 180);
    const double error = range_of(scan, i) - truth;
    sum += error, sum_sq += error * error;
  }
  const double n = double(scan.size());
  const double mean = sum / n, sigma = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 0, 4 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(sigma, 0.05,
              4 * 0.05 / std::sqrt(2 * n));  // sampling error of a std is sigma/sqrt(2n)
}

TEST(Lidar, DropoutLosesTheConfiguredShareOfReturns) {
  LidarModel model = ideal_model({-30}, 20000);
  model.dropout = 0.25;
  const Scanner scanner(Scene::preset("flat"), model);
  const double kept = double(scanner.scan(sensor_at(0, 0, 1), 3).size()) / 20000;
  EXPECT_NEAR(kept, 0.75, 4 * std::sqrt(0.25 * 0.75 / 20000));
}

TEST(Lidar, ReturnsOutsideTheRangeLimitsAreLost) {
  LidarModel model = ideal_model({-90, -30, -5}, 64);
  model.min_range = 1.0;  // the -90 deg beam sees the ground at 0.8 m: lost
  model.max_range = 5.0;  // the -5 deg beam sees it at 9.2 m: lost
  const Scanner scanner(Scene::preset("flat"), model);
  const Scan scan = scanner.scan(sensor_at(0, 0, 0.8), 0);
  ASSERT_EQ(scan.size(), 64u);
  for (std::size_t i = 0; i < scan.size(); ++i) EXPECT_EQ(scan.ring[i], 1);
}

TEST(Lidar, SameSeedSameScanAnyThreadCountOtherSeedOtherScan) {
  LidarModel model = LidarModel::preset("os1-64-512");
  model.dropout = 0.05;
  const Scene scene = Scene::preset("complex", 2);
  Scanner scanner(scene, model);
  const Eigen::Isometry3d T = sensor_at(0, 0, 0.8);
  const Scan a = scanner.scan(T, 5, 3);
  scanner.set_threads(1);
  const Scan b = scanner.scan(T, 5, 3);
  scanner.set_threads(2);
  const Scan c = scanner.scan(T, 5, 3);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_TRUE(a.xyzi == b.xyzi && a.ring == b.ring && a.column == b.column) << "1 thread differs";
  EXPECT_TRUE(a.xyzi == c.xyzi && a.ring == c.ring) << "2 threads differ";
  EXPECT_FALSE(a.xyzi == scanner.scan(T, 6, 3).xyzi) << "another seed gave the same noise";
  EXPECT_FALSE(a.xyzi == scanner.scan(T, 5, 4).xyzi) << "another frame gave the same noise";
}

TEST(Lidar, TerrainIsWhereTheSceneSaysInEveryPreset) {
  // Rays straight down from above: the terrain (pit floors and the lower side of a drop-off
  // included) is at surface_height, an obstacle is above it, and nothing leaks through.
  // Holes cut into a rough slope: clipped ground cells, walls that follow the rim.
  SceneSpec rough_holes;
  rough_holes.name = "rough slope with holes";
  rough_holes.ground.roughness = 0.1;
  rough_holes.ground.roughness_seed = 4;
  rough_holes.ground.grade = 0.1;
  rough_holes.ground.slope_yaw = 0.5;
  rough_holes.pits.push_back({{4, -1.5}, 1.8, 1.2, 0.5, 0.3, 0.2, 8});
  rough_holes.trenches.push_back({{7, 0}, -0.2, 0.9, 0.4, 20});
  rough_holes.dropoffs.push_back({{11, 0}, 0.1, 0.6, 10});
  rough_holes.boxes.push_back({{4, 1.5}, 1.0, 0.7, 0.5, 0.6});
  std::vector<SceneSpec> specs = {rough_holes};
  for (const char* name : {"pit", "trench", "dropoff", "rough", "irregular", "complex", "slope"})
    specs.push_back(preset_spec(name, 1));
  for (const SceneSpec& spec : specs) {
    SCOPED_TRACE(spec.name);
    const Scene scene(spec);
    const Scanner scanner(scene, ideal_model({0}, 16));
    int obstacle_hits = 0, hole_hits = 0;
    for (double x = -2; x <= 14; x += 0.073) {
      for (double y = -3; y <= 3; y += 0.31) {
        const auto hit = scanner.cast({x, y, 20}, {0, 0, -1});
        ASSERT_TRUE(hit.has_value()) << "ray leaked at " << x << ", " << y;
        const double surface = scene.surface_height({x, y});
        if (hit->surface == Surface::obstacle) {
          EXPECT_GT(hit->point.z(), surface - 1e-4);
          ++obstacle_hits;
        } else {
          EXPECT_NEAR(hit->point.z(), surface, 1e-4) << "at " << x << ", " << y;
          hole_hits += scene.ground_height({x, y}) - hit->point.z() > 0.1;
        }
      }
    }
    EXPECT_EQ(hole_hits > 0, !scene.holes().empty());
    EXPECT_EQ(obstacle_hits > 0, !scene.truth().positives.empty());
  }
}

TEST(Lidar, APitIsARealHoleWithWallsAndAFloor) {
  SceneSpec spec;
  spec.pits.push_back({{5, 0}, 2.0, 1.0, 0.5, 0});  // x 4..6, y -0.5..0.5, floor at -0.5
  const Scene scene(spec);
  LidarModel model = LidarModel::preset("os1-128");
  model.range_sigma = 0;
  const Scanner scanner(scene, model);
  // From inside the pit, level rays meet its four walls.
  const Eigen::Vector3d inside(5, 0, -0.25);
  EXPECT_NEAR(scanner.cast(inside, {1, 0, 0})->point.x(), 6.0, 1e-4);
  EXPECT_NEAR(scanner.cast(inside, {-1, 0, 0})->point.x(), 4.0, 1e-4);
  EXPECT_NEAR(scanner.cast(inside, {0, 1, 0})->point.y(), 0.5, 1e-4);
  EXPECT_NEAR(scanner.cast(inside, {0, -1, 0})->point.y(), -0.5, 1e-4);
  EXPECT_NEAR(scanner.cast(inside, {0, 0, -1})->point.z(), -0.5, 1e-4);
  // Seen from the robot, what lies below the ground is the far wall and floor, inside the pit.
  const Scan scan = scanner.scan(sensor_at(0, 0, 0.8), 0);
  int below = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p(scan.xyzi[4 * i], scan.xyzi[4 * i + 1], scan.xyzi[4 * i + 2] + 0.8);
    if (p.z() > -0.1) continue;  // ground (and noise around it)
    ++below;
    EXPECT_TRUE(p.x() > 3.99 && p.x() < 6.01 && std::abs(p.y()) < 0.51) << p.transpose();
  }
  EXPECT_GT(below, 20);
}

TEST(Lidar, TallObstacleCastsAShadowWithoutAHole) {
  const Scene scene = Scene::preset("tall", 0);
  const Scanner scanner(scene, LidarModel::preset("os1-64"));
  const Scan scan = scanner.scan(sensor_at(0, 0, 0.8), 0);
  const PositiveObstacle& wall = scene.truth().positives[0];
  ASSERT_GT(wall.height, 0.8);
  EXPECT_TRUE(scene.truth().negatives.empty() && scene.truth().trenches.empty());
  // Straight behind the wall (within its angular shadow) no terrain point comes back.
  int behind = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double x = scan.xyzi[4 * i], y = scan.xyzi[4 * i + 1];
    behind += x > wall.center.x() + 1.0 && x < 12 && std::abs(y) < 0.2 * (x / wall.center.x());
  }
  EXPECT_EQ(behind, 0);
}

TEST(Lidar, PresetBeamTables) {
  const LidarModel vlp = LidarModel::preset("vlp16");
  EXPECT_EQ(vlp.beams(), 16);
  EXPECT_EQ(vlp.columns, 1800);
  EXPECT_DOUBLE_EQ(vlp.elevations_deg.front(), -15);
  EXPECT_DOUBLE_EQ(vlp.elevations_deg.back(), 15);
  EXPECT_NEAR(vlp.elevations_deg[1] - vlp.elevations_deg[0], 2, 1e-12);
  const LidarModel hdl = LidarModel::preset("hdl32");
  EXPECT_EQ(hdl.beams(), 32);
  EXPECT_DOUBLE_EQ(hdl.elevations_deg.front(), -30.67);
  EXPECT_DOUBLE_EQ(hdl.elevations_deg.back(), 10.67);
  EXPECT_EQ(LidarModel::preset("os1-64").beams(), 64);
  EXPECT_EQ(LidarModel::preset("os1-64").columns, 1024);
  EXPECT_EQ(LidarModel::preset("os1-64-512").columns, 512);
  EXPECT_EQ(LidarModel::preset("os1-64-2048").columns, 2048);
  EXPECT_DOUBLE_EQ(LidarModel::preset("os1-64").elevations_deg.back(), 16.6);
  EXPECT_EQ(LidarModel::preset("os1-128").beams(), 128);
  EXPECT_DOUBLE_EQ(LidarModel::preset("os1-128").elevations_deg.front(), -22.5);
  EXPECT_EQ(LidarModel::preset("os1-128-2048").beams(), 128);
  EXPECT_EQ(LidarModel::preset("os1-128-2048").columns, 2048);
  for (const std::string& name : LidarModel::preset_names()) {
    const LidarModel model = LidarModel::preset(name);
    EXPECT_EQ(model.name, name);
    EXPECT_TRUE(std::is_sorted(model.elevations_deg.begin(), model.elevations_deg.end()));
    EXPECT_DOUBLE_EQ(model.range_sigma, 0.02);
    EXPECT_DOUBLE_EQ(model.sensor_model().range_sigma, 0.02);
    EXPECT_EQ(model.sensor_model().name, name);
  }
  EXPECT_THROW(LidarModel::preset("hdl128"), Error);
}

// The ring spacing that clustering bridges (sensor.vertical_resolution): the largest step of the
// beam table, and what `--sensor NAME` sets for a real sensor of that name.
TEST(Lidar, TheDetectorKnowsTheLargestAngleBetweenRings) {
  const double deg = std::numbers::pi / 180;
  EXPECT_NEAR(LidarModel::preset("vlp16").sensor_model().vertical_resolution, 2.0 * deg, 1e-12);
  EXPECT_NEAR(LidarModel::preset("hdl32").sensor_model().vertical_resolution, 41.34 / 31 * deg, 1e-12);
  EXPECT_NEAR(LidarModel::preset("hdl64").sensor_model().vertical_resolution, (24.8 - 8.83) / 31 * deg, 1e-12);
  // And the beam's angular spread: `relief eval` and the scene tests run the detector with the
  // figure `relief detect --sensor NAME` takes (the range noise is the scene's, drawn by the scan).
  for (const std::string& name : SensorModel::preset_names()) {
    EXPECT_NEAR(SensorModel::preset(name).vertical_resolution, LidarModel::preset(name).sensor_model().vertical_resolution,
                1e-9)
        << name;
    EXPECT_DOUBLE_EQ(SensorModel::preset(name).beam_divergence, LidarModel::preset(name).sensor_model().beam_divergence)
        << name;
    // The highest beam: above it an obstacle's height is a lower bound.
    EXPECT_NEAR(SensorModel::preset(name).top_elevation, LidarModel::preset(name).sensor_model().top_elevation,
                1e-9)
        << name;
  }
  EXPECT_NEAR(LidarModel::preset("hdl64").sensor_model().top_elevation, 2.0 * deg, 1e-12);
  EXPECT_EQ(ideal_model({-10}, 16).sensor_model().vertical_resolution, 0.0);  // one ring: no gap between rings
  EXPECT_NEAR(ideal_model({-10}, 16).sensor_model().top_elevation, -10 * deg, 1e-12);
}

TEST(Lidar, InvalidModelsAndPosesAreRefused) {
  const Scene scene = Scene::preset("flat");
  EXPECT_THROW(Scanner(scene, ideal_model({}, 16)), Error);
  EXPECT_THROW(Scanner(scene, ideal_model({-100}, 16)), Error);
  EXPECT_THROW(Scanner(scene, ideal_model({-10}, 0)), Error);
  LidarModel bad = ideal_model({-10}, 16);
  bad.dropout = 1.5;
  try {
    Scanner scanner(scene, bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dropout"), std::string::npos) << e.what();
  }
  const Scanner scanner(scene, ideal_model({-10}, 16));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().x() = std::nan("");
  EXPECT_THROW(scanner.scan(T, 0), Error);
  EXPECT_THROW(scanner.cast({0, 0, 1}, {0, 0, 0}), Error);
}

// Throughput of the 64 x 1024 preset (median of several scans), printed for the record. The
// bound is loose on purpose: sanitiser and debug builds must pass too.
TEST(Lidar, Os1_64ScanTime) {
  const Scene scene = Scene::preset("complex", 0);
  const Scanner scanner(scene, LidarModel::preset("os1-64"));
  const Eigen::Isometry3d T = sensor_at(0, 0, 0.8);
  std::vector<double> ms;
  std::size_t points = 0;
  for (int i = 0; i < 15; ++i) {
    const auto start = std::chrono::steady_clock::now();
    points = scanner.scan(T, 1, std::uint64_t(i)).size();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("[ timing ] os1-64 (64 x 1024) scan of 'complex': median %.2f ms, %zu points\n",
              ms[ms.size() / 2], points);
  RecordProperty("median_ms", std::to_string(ms[ms.size() / 2]));
  EXPECT_LT(ms[ms.size() / 2], 1000.0);
}

}  // namespace
}  // namespace relief::sim
