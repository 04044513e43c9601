// Movers scanned where they are at the scan's time, the ego body in the scan, the HDL-64E beam
// table, and the pose glitch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "relief/error.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/sequence.hpp"

#include "sim/sim_test_support.hpp"

namespace relief::sim {
namespace {

constexpr double kPi = std::numbers::pi;
using test::ideal_model;
using test::point_of;
using test::sensor_at;

std::vector<Eigen::Vector3d> points_on(const Scan& scan, Surface surface) {
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.surface[i] == surface) points.push_back(point_of(scan, i));
  return points;
}

// A pedestrian walking +y at 1.5 m/s from (6, -3): at (6, 0) at t = 2 s.
SceneSpec walker_scene() {
  SceneSpec spec;
  MoverSpec walker;
  walker.start = {6, -3};
  walker.heading = kPi / 2;
  walker.speed = 1.5;
  spec.movers.push_back(walker);
  return spec;
}

TEST(Movers, PointsAreWhereTheMoverIsAtFrameOverRotationHz) {
  const Scene scene(walker_scene());
  EXPECT_TRUE(scene.truth().positives.empty()) << "truth() is the static world";
  const std::vector<double> elevations = {-6, -3, 0, 3, 6};
  for (double rotation_hz : {10.0, 20.0}) {
    LidarModel model = ideal_model(elevations, 2048);
    model.rotation_hz = rotation_hz;
    const Scanner scanner(scene, model);
    for (std::uint64_t frame : {0u, 10u, 20u}) {
      const double t = double(frame) / rotation_hz;
      const Eigen::Vector2d at = position_at(scene.spec().movers[0], t);
      EXPECT_NEAR(at.y(), -3 + 1.5 * t, 1e-12);
      const GroundTruth truth = scene.truth_at(t);
      ASSERT_EQ(truth.positives.size(), 1u);
      EXPECT_NEAR((truth.positives[0].center.head<2>() - at).norm(), 0, 1e-12);
      EXPECT_DOUBLE_EQ(truth.positives[0].height, 1.75);

      const auto points = points_on(scanner.scan(sensor_at(0, 0, 0.8), 3, frame), Surface::moving);
      ASSERT_GT(points.size(), 5u) << "t = " << t;
      for (const Eigen::Vector3d& p : points) {
        // Inside the 0.35 x 0.5 m box (along x 0.35 across, heading +y) at its position.
        EXPECT_LE(std::abs(p.x() - at.x()), 0.5 * 0.5 + 1e-4) << "t = " << t;
        EXPECT_LE(std::abs(p.y() - at.y()), 0.5 * 0.35 + 1e-4) << "t = " << t;
        EXPECT_GE(p.z() + 0.8, -0.02);
        EXPECT_LE(p.z() + 0.8, 1.75 + 1e-4);
      }
    }
  }
  // cast() is the static world: the walker is not there.
  const Scanner scanner(scene, ideal_model(elevations, 16));
  EXPECT_FALSE(scanner.cast({0, -3, 1.0}, {1, 0, 0}).has_value());
}

TEST(Movers, StartTimeHoldsItAndACarMoverHasTheParkedCar_sShape) {
  SceneSpec spec;
  MoverSpec car;
  car.kind = MoverKind::car;
  car.start = {6, 0};
  car.heading = 0;
  car.speed = 5;
  car.start_time = 1.0;
  spec.movers.push_back(car);
  const Scene moving(spec);
  EXPECT_EQ(position_at(car, 0.5), car.start);
  EXPECT_NEAR(position_at(car, 1.4).x(), 8.0, 1e-12);
  SceneSpec parked_spec;
  parked_spec.cars.push_back({});
  parked_spec.cars[0].center = {6, 0};
  const Scene parked(parked_spec);

  // Level beams at the body (0.8 m) and the cabin (1.3 m) meet the same faces.
  const Scanner moving_scanner(moving, ideal_model({0}, 1024));
  const Scanner parked_scanner(parked, ideal_model({0}, 1024));
  for (double z : {0.8, 1.3}) {
    const Scan a = moving_scanner.scan(sensor_at(0, 0, z), 0, 5);  // t = 0.5: still at start
    const Scan b = parked_scanner.scan(sensor_at(0, 0, z), 0, 5);
    const auto pa = points_on(a, Surface::moving), pb = points_on(b, Surface::obstacle);
    ASSERT_EQ(pa.empty(), pb.empty()) << "z " << z;
    if (pa.empty()) continue;
    double near_a = 1e9, near_b = 1e9;
    for (const auto& p : pa) near_a = std::min(near_a, p.x());
    for (const auto& p : pb) near_b = std::min(near_b, p.x());
    EXPECT_NEAR(near_a, near_b, 1e-3) << "z " << z;
  }
  // Under the body only the wheels come back (their inner faces 0.68 m from the centre line).
  const auto low = points_on(moving_scanner.scan(sensor_at(0, 0, 0.15), 0, 5), Surface::moving);
  ASSERT_FALSE(low.empty());
  for (const auto& p : low) EXPECT_GT(std::abs(p.y()), 0.68 - 1e-4) << p.transpose();
  // At the body's height the rear face at 6 - 2.25 = 3.75 m.
  const auto rear = points_on(moving_scanner.scan(sensor_at(0, 0, 0.8), 0, 5), Surface::moving);
  ASSERT_FALSE(rear.empty());
  EXPECT_NEAR(std::min_element(rear.begin(), rear.end(),
                               [](const auto& a, const auto& b) { return a.x() < b.x(); })
                  ->x(),
              3.75, 1e-4);
  // At t = 1.4 it has moved on by 2 m.
  const auto later = points_on(moving_scanner.scan(sensor_at(0, 0, 0.8), 0, 14), Surface::moving);
  ASSERT_FALSE(later.empty());
  double nearest = 1e9;
  for (const auto& p : later) nearest = std::min(nearest, p.x());
  EXPECT_NEAR(nearest, 5.75, 1e-4);
}

TEST(Movers, InvalidMoversAreRefusedNamingTheField) {
  SceneSpec spec = walker_scene();
  spec.movers[0].speed = -1;
  EXPECT_THROW(Scene{spec}, Error);
  try {
    Scene scene(spec);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("movers[0].speed"), std::string::npos) << e.what();
  }
  spec = walker_scene();
  spec.movers[0].kind = MoverKind::car;
  spec.movers[0].car.wheel_radius = std::nan("");
  try {
    Scene scene(spec);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("movers[0].car.wheel_radius"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(Scene(walker_scene()).truth_at(std::nan("")), Error);
}

TEST(Body, BoxesGiveBodyPointsAndNoneWhenTheOriginIsInside) {
  const Scene scene = Scene::preset("flat");
  LidarModel model = ideal_model({-4, 0, 4, 8, 12}, 720);
  // A mast 1.2-1.5 m ahead of the sensor, from its height up 0.3 m.
  model.body.emplace_back(Eigen::Vector3d(1.2, -0.1, 0.0), Eigen::Vector3d(1.5, 0.1, 0.3));
  const Scanner scanner(scene, model);
  const Scan scan = scanner.scan(sensor_at(2, 1, 0.8), 0);
  const auto body = points_on(scan, Surface::body);
  ASSERT_GT(body.size(), 3u);
  for (const Eigen::Vector3d& p : body) {
    EXPECT_GE(p.x(), 1.2 - 1e-4);
    EXPECT_LE(p.x(), 1.5 + 1e-4);
    EXPECT_LE(std::abs(p.y()), 0.1 + 1e-4);
    EXPECT_GE(p.z(), -1e-4);
    EXPECT_LE(p.z(), 0.3 + 1e-4);
  }
  // It moves with the sensor: turned by 90 degrees the points are the same in the sensor frame.
  Eigen::Isometry3d turned = sensor_at(2, 1, 0.8);
  turned.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_EQ(points_on(scanner.scan(turned, 0), Surface::body).size(), body.size());

  // A box around the sensor (its housing) returns nothing: the scan is as without it.
  LidarModel housing = ideal_model({-4, 0, 4, 8, 12}, 720);
  const Scan bare = Scanner(scene, housing).scan(sensor_at(2, 1, 0.8), 0);
  housing.body.emplace_back(Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(0.1, 0.1, 0.1));
  const Scan inside = Scanner(scene, housing).scan(sensor_at(2, 1, 0.8), 0);
  EXPECT_TRUE(points_on(inside, Surface::body).empty());
  EXPECT_TRUE(inside.xyzi == bare.xyzi);

  LidarModel bad = ideal_model({0}, 16);
  bad.body.emplace_back(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1));  // min > max
  try {
    Scanner s(scene, bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("body[0]"), std::string::npos) << e.what();
  }
}

TEST(Body, VehicleBodiesReproduceWhatRealScansShow) {
  const Scene scene = Scene::preset("flat");
  // KITTI: an HDL-64E 1.73 m up on a car. The roof (0.2 m below the sensor) comes back on the
  // beams that hit it beyond the 0.9 m minimum range, and hides the road around the car.
  LidarModel hdl = LidarModel::preset("hdl64");
  hdl.body = vehicle_body(1.73);
  ASSERT_EQ(hdl.body.size(), 2u);
  EXPECT_NEAR(hdl.body[1].max().z(), -0.2, 1e-12);
  EXPECT_NEAR(hdl.body[0].min().z(), -1.73, 1e-12);
  const Scan car = Scanner(scene, hdl).scan(sensor_at(0, 0, 1.73), 0);
  const auto roof = points_on(car, Surface::body);
  ASSERT_GT(roof.size(), 100u);
  for (const auto& p : roof) {
    EXPECT_GE(p.x(), -2.8 - 1e-4);
    EXPECT_LE(p.x(), 2.2 + 1e-4);
    EXPECT_LE(std::abs(p.y()), 0.9 + 1e-4);
    EXPECT_LE(p.z(), -0.2 + 0.05);
  }
  for (const auto& p : points_on(car, Surface::terrain))
    EXPECT_FALSE(p.x() > -2.8 && p.x() < 2.2 && std::abs(p.y()) < 0.9) << p.transpose();

  // A small robot, VLP-16 0.8 m up: points 0.8-1.1 m above the road, 1.2-1.5 m from the sensor.
  LidarModel vlp = LidarModel::preset("vlp16");
  vlp.range_sigma = 0;
  vlp.body = vehicle_body(0.8);
  const auto mast = points_on(Scanner(scene, vlp).scan(sensor_at(0, 0, 0.8), 0), Surface::body);
  ASSERT_GT(mast.size(), 3u);
  for (const auto& p : mast) {
    EXPECT_GE(p.z() + 0.8, 0.8 - 1e-4);
    EXPECT_LE(p.z() + 0.8, 1.1 + 1e-4);
    EXPECT_GE(p.head<2>().norm(), 1.2 - 1e-4);
    EXPECT_LE(p.head<2>().norm(), 1.5 + 0.11);
  }
  EXPECT_THROW(vehicle_body(0), Error);
  EXPECT_THROW(vehicle_body(std::nan("")), Error);
}

TEST(Lidar, Hdl64HasKitti_sBeamTable) {
  const auto names = LidarModel::preset_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "hdl64"), names.end());
  const LidarModel hdl = LidarModel::preset("hdl64");
  EXPECT_EQ(hdl.name, "hdl64");
  ASSERT_EQ(hdl.beams(), 64);
  EXPECT_EQ(hdl.columns, 2083);
  EXPECT_DOUBLE_EQ(hdl.rotation_hz, 10);
  EXPECT_DOUBLE_EQ(hdl.range_sigma, 0.02);
  EXPECT_DOUBLE_EQ(hdl.max_range, 120);
  EXPECT_NEAR(hdl.min_range, 0.9, 0.2);
  EXPECT_DOUBLE_EQ(hdl.elevations_deg.front(), -24.8);
  EXPECT_DOUBLE_EQ(hdl.elevations_deg.back(), 2.0);
  EXPECT_TRUE(std::is_sorted(hdl.elevations_deg.begin(), hdl.elevations_deg.end()));
  // Two blocks: the lower 32 beams about 1/2 deg apart, the upper 32 about 1/3 deg apart.
  EXPECT_DOUBLE_EQ(hdl.elevations_deg[31], -8.83);
  EXPECT_DOUBLE_EQ(hdl.elevations_deg[32], -8.33);
  for (int i = 0; i + 1 < 32; ++i) {
    EXPECT_NEAR(hdl.elevations_deg[i + 1] - hdl.elevations_deg[i], 0.515, 0.01);
    EXPECT_NEAR(hdl.elevations_deg[33 + i] - hdl.elevations_deg[32 + i], 1.0 / 3, 0.01);
  }
  EXPECT_TRUE(hdl.body.empty());
  // At KITTI's 1.73 m the lowest beam meets flat ground 1.73 / tan(24.8 deg) = 3.75 m away.
  LidarModel ideal = hdl;
  ideal.range_sigma = 0;
  const Scan scan = Scanner(Scene::preset("flat"), ideal).scan(sensor_at(0, 0, 1.73), 0);
  double nearest = 1e9;
  for (std::size_t i = 0; i < scan.size(); ++i)
    nearest = std::min(nearest, point_of(scan, i).head<2>().norm());
  EXPECT_NEAR(nearest, 1.73 / std::tan(24.8 * kPi / 180), 1e-3);
}

TEST(Trajectory, AGlitchMovesOnlyThatFrame_sReportedPose) {
  const Scene scene = Scene::preset("flat");
  TrajectoryOptions options;
  options.frames = 8;
  options.position_sigma = 0.01;
  options.angle_sigma = 0.001;
  const Trajectory plain = make_trajectory(scene, options);
  options.glitch_frame = 5;
  options.glitch_offset = {0.5, -1.0, 5.0};
  options.glitch_yaw = 0.3;
  const Trajectory glitched = make_trajectory(scene, options);
  ASSERT_EQ(glitched.poses.size(), 8u);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(glitched.true_poses[k].matrix(), plain.true_poses[k].matrix()) << k;
    EXPECT_EQ(glitched.poses[k].covariance, plain.poses[k].covariance) << k;
    if (k == 5) continue;
    EXPECT_EQ(glitched.poses[k].T_world_sensor.matrix(), plain.poses[k].T_world_sensor.matrix())
        << k;
  }
  const Eigen::Isometry3d& a = plain.poses[5].T_world_sensor;
  const Eigen::Isometry3d& b = glitched.poses[5].T_world_sensor;
  EXPECT_NEAR((b.translation() - a.translation() - options.glitch_offset).norm(), 0, 1e-12);
  const Eigen::Matrix3d turn = b.linear() * a.linear().transpose();
  EXPECT_NEAR(std::atan2(turn(1, 0), turn(0, 0)), 0.3, 1e-12);
  EXPECT_NEAR(turn(2, 2), 1, 1e-12);

  options.glitch_frame = 8;
  EXPECT_THROW(make_trajectory(scene, options), Error);
  options.glitch_frame = -2;
  EXPECT_THROW(make_trajectory(scene, options), Error);
  options.glitch_frame = 2;
  options.glitch_offset.x() = std::nan("");
  try {
    make_trajectory(scene, options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("glitch_offset"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace relief::sim
