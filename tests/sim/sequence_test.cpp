// Trajectories (ground-following poses, stops, pose noise), truth.json, and sequences on disk.
#include "relief/sim/sequence.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "relief/error.hpp"
#include "relief/io/sequence_io.hpp"

namespace relief::sim {
namespace {

TEST(Trajectory, OnFlatGroundTheSensorRidesLevelAtItsHeight) {
  const Scene scene = Scene::preset("flat");
  TrajectoryOptions options;
  options.frames = 11;
  options.speed = 2.0;
  options.rate_hz = 10;
  const Trajectory trajectory = make_trajectory(scene, options);
  ASSERT_EQ(trajectory.poses.size(), 11u);
  ASSERT_EQ(trajectory.true_poses.size(), 11u);
  for (int k = 0; k < 11; ++k) {
    const Eigen::Isometry3d& T = trajectory.true_poses[k];
    EXPECT_NEAR(T.translation().x(), 0.2 * k, 1e-12);
    EXPECT_NEAR(T.translation().y(), 0, 1e-12);
    EXPECT_NEAR(T.translation().z(), 0.8, 1e-12);
    EXPECT_TRUE(T.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_DOUBLE_EQ(trajectory.poses[k].stamp, k / 10.0);
    EXPECT_TRUE(trajectory.poses[k].T_world_sensor.isApprox(T, 0));  // no noise asked for
    EXPECT_TRUE(trajectory.poses[k].covariance.isZero(0));
  }
}

TEST(Trajectory, OnASlopeTheSensorIsTilted) {
  const Scene scene = Scene::preset("slope");  // 15 % uphill along +x
  const Trajectory trajectory = make_trajectory(scene, {});
  for (const Eigen::Isometry3d& T : trajectory.true_poses) {
    const Eigen::Vector3d x_axis = T.linear().col(0), z_axis = T.linear().col(2);
    EXPECT_NEAR(std::atan2(x_axis.z(), x_axis.head<2>().norm()), std::atan(0.15), 1e-9)
        << "nose up the hill";
    EXPECT_TRUE(z_axis.isApprox(scene.ground_normal(T.translation().head<2>()), 1e-12));
    EXPECT_NEAR(T.translation().z(), 0.15 * T.translation().x() + 0.8, 1e-9);
    EXPECT_TRUE((T.linear().transpose() * T.linear()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  }
  // A scan from the tilted pose lands on the slope.
  LidarModel model = LidarModel::preset("vlp16");
  model.range_sigma = 0;
  const Scan scan = Scanner(scene, model).scan(trajectory.true_poses[5], 0);
  ASSERT_GT(scan.size(), 1000u);
  for (std::size_t i = 0; i < scan.size(); i += 7) {
    const Eigen::Vector3d p =
        trajectory.true_poses[5] *
        Eigen::Vector3d(scan.xyzi[4 * i], scan.xyzi[4 * i + 1], scan.xyzi[4 * i + 2]);
    EXPECT_NEAR(p.z(), 0.15 * p.x(), 2e-4);
  }
}

TEST(Trajectory, StopsBeforeTheFirstHoleInItsPath) {
  const Scene scene = Scene::preset("pit", 4);
  TrajectoryOptions options;
  options.frames = 100;  // 10 s at 1 m/s would drive into the pit
  const Trajectory trajectory = make_trajectory(scene, options);
  const double free = free_distance(scene, {0, 0}, 0, options.corridor_half_width);
  ASSERT_TRUE(std::isfinite(free));
  EXPECT_NEAR(trajectory.true_poses.back().translation().x(), free - options.stop_distance, 1e-12);
  EXPECT_GT(free, 2.0);
  EXPECT_TRUE(std::isinf(free_distance(Scene::preset("flat"), {0, 0}, 0, 0.4)));
  // Facing away from the pit, nothing is in the way.
  EXPECT_TRUE(std::isinf(free_distance(scene, {0, 0}, std::numbers::pi, 0.4)));
}

TEST(Trajectory, PoseNoiseHasItsCovariance) {
  const Scene scene = Scene::preset("flat");
  TrajectoryOptions options;
  options.frames = 4000;
  options.speed = 0;
  options.position_sigma = 0.05;
  options.angle_sigma = 0.01;
  options.noise_seed = 3;
  const Trajectory trajectory = make_trajectory(scene, options);
  double sum_sq_x = 0, sum_sq_yaw = 0;
  for (std::size_t k = 0; k < trajectory.poses.size(); ++k) {
    const Pose& pose = trajectory.poses[k];
    EXPECT_DOUBLE_EQ(pose.covariance(0, 0), 0.05 * 0.05);
    EXPECT_DOUBLE_EQ(pose.covariance(5, 5), 0.01 * 0.01);
    sum_sq_x += std::pow(
        pose.T_world_sensor.translation().x() - trajectory.true_poses[k].translation().x(), 2);
    const Eigen::Matrix3d& R = pose.T_world_sensor.linear();
    sum_sq_yaw += std::pow(std::atan2(R(1, 0), R(0, 0)), 2);
  }
  const double n = double(trajectory.poses.size());
  EXPECT_NEAR(std::sqrt(sum_sq_x / n), 0.05, 4 * 0.05 / std::sqrt(2 * n));
  EXPECT_NEAR(std::sqrt(sum_sq_yaw / n), 0.01, 4 * 0.01 / std::sqrt(2 * n));
}

TEST(Trajectory, BadOptionsAreRefused) {
  const Scene scene = Scene::preset("flat");
  TrajectoryOptions options;
  options.frames = 0;
  EXPECT_THROW(make_trajectory(scene, options), Error);
  options = {};
  options.rate_hz = -1;
  EXPECT_THROW(make_trajectory(scene, options), Error);
  options = {};
  options.position_sigma = std::nan("");
  EXPECT_THROW(make_trajectory(scene, options), Error);
}

TruthRecord record_of(const Scene& scene) {
  TruthRecord record;
  record.truth = scene.truth();
  record.scene = scene.name();
  record.seed = scene.spec().seed;
  record.sensor = "os1-64";
  record.sensor_height = 0.8;
  record.scan_seed = 0xfedcba9876543210ULL;  // above 2^63: must stay unsigned
  record.pose_covariance_diagonal = {1e-4, 1e-4, 2e-4, 1e-6, 1e-6, 3e-6};
  return record;
}

void expect_same_truth(const TruthRecord& a, const TruthRecord& b) {
  EXPECT_EQ(a.scene, b.scene);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.sensor, b.sensor);
  EXPECT_EQ(a.sensor_height, b.sensor_height);
  EXPECT_EQ(a.scan_seed, b.scan_seed);
  EXPECT_EQ(a.frame_rate, b.frame_rate);
  EXPECT_EQ(a.pose_covariance_diagonal, b.pose_covariance_diagonal);
  ASSERT_EQ(a.truth.positives.size(), b.truth.positives.size());
  for (std::size_t i = 0; i < a.truth.positives.size(); ++i) {
    const auto &p = a.truth.positives[i], &q = b.truth.positives[i];
    EXPECT_EQ(p.center, q.center);
    EXPECT_EQ(p.length, q.length);
    EXPECT_EQ(p.width, q.width);
    EXPECT_EQ(p.height, q.height);
    EXPECT_EQ(p.yaw, q.yaw);
    EXPECT_EQ(p.footprint, q.footprint);
    EXPECT_EQ(p.ground_height, q.ground_height);
  }
  const auto same_edge = [](const HoleEdge& e, const HoleEdge& f) {
    return e.center == f.center && e.ends == f.ends && e.normal_yaw == f.normal_yaw &&
           e.width == f.width && e.base_height == f.base_height;
  };
  ASSERT_EQ(a.truth.negatives.size(), b.truth.negatives.size());
  for (std::size_t i = 0; i < a.truth.negatives.size(); ++i) {
    EXPECT_TRUE(same_edge(a.truth.negatives[i].edge, b.truth.negatives[i].edge));
    EXPECT_EQ(a.truth.negatives[i].depth, b.truth.negatives[i].depth);
  }
  ASSERT_EQ(a.truth.trenches.size(), b.truth.trenches.size());
  for (std::size_t i = 0; i < a.truth.trenches.size(); ++i) {
    EXPECT_TRUE(same_edge(a.truth.trenches[i].edge, b.truth.trenches[i].edge));
    EXPECT_EQ(a.truth.trenches[i].span, b.truth.trenches[i].span);
    EXPECT_EQ(a.truth.trenches[i].depth, b.truth.trenches[i].depth);
  }
}

TEST(TruthJson, RoundTripsEveryPresetExactly) {
  for (const std::string& name : preset_names()) {
    SCOPED_TRACE(name);
    const TruthRecord record = record_of(Scene::preset(name, 11));
    expect_same_truth(parse_truth_json(truth_to_json(record), "test"), record);
  }
}

TEST(TruthJson, UsesTheDetectionFieldNames) {
  const std::string text = truth_to_json(record_of(Scene::preset("complex", 1)));
  for (const char* field :
       {"\"type\": \"positive\"", "\"center\"", "\"footprint\"", "\"type\": \"negative\"",
        "\"edge_center\"", "\"normal_yaw\"", "\"edge_width\"", "\"depth\"",
        "\"scene\": \"complex\"", "\"sensor_height\""})
    EXPECT_NE(text.find(field), std::string::npos) << field;
  EXPECT_NE(truth_to_json(record_of(Scene::preset("trench", 1))).find("\"span\""),
            std::string::npos);
}

TEST(TruthJson, MalformedTextIsRefusedNamingTheField) {
  std::string text = truth_to_json(record_of(Scene::preset("pit", 1)));
  const auto expect_error = [](const std::string& bad, const std::string& needle) {
    try {
      parse_truth_json(bad, "truth.json");
      FAIL() << "expected an error mentioning " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("{", "truth.json");
  std::string missing = text;
  missing.replace(missing.find("\"depth\""), 7, "\"deep\"");
  expect_error(missing, "obstacles[0].depth");
  std::string unknown = text;
  unknown.replace(unknown.find("\"negative\""), 10, "\"crater\"");
  expect_error(unknown, "crater");
  EXPECT_THROW(read_truth_json("/nonexistent/truth.json"), Error);
}

#if RELIEF_SIM_WITH_IO
TEST(Sequence, AWrittenSequenceReadsBackIdentically) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("relief_sim_sequence_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Scene scene = Scene::preset("irregular", 3);
  LidarModel model = LidarModel::preset("vlp16");
  model.dropout = 0.01;
  const Scanner scanner(scene, model);
  TrajectoryOptions options;
  options.frames = 4;
  options.position_sigma = 0.02;
  options.angle_sigma = 0.002;
  const Trajectory trajectory = make_trajectory(scene, options);
  write_sequence(dir, scene, scanner, trajectory, 99);

  EXPECT_TRUE(std::filesystem::exists(dir / "velodyne" / "000003.bin"));
  const SequenceData data = read_sequence(dir);
  ASSERT_EQ(data.poses.size(), 4u);
  ASSERT_EQ(data.true_poses.size(), 4u);
  ASSERT_EQ(data.clouds.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(data.poses[k].matrix(), trajectory.poses[k].T_world_sensor.matrix());
    EXPECT_EQ(data.true_poses[k].matrix(), trajectory.true_poses[k].matrix());
    EXPECT_TRUE(data.clouds[k] == scanner.scan(trajectory.true_poses[k], 99, k).xyzi)
        << "frame " << k;
  }
  TruthRecord expected = record_of(scene);
  expected.sensor = "vlp16";
  expected.scan_seed = 99;
  expected.pose_covariance_diagonal = {4e-4, 4e-4, 4e-4, 4e-6, 4e-6, 4e-6};
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(data.truth.pose_covariance_diagonal[i], expected.pose_covariance_diagonal[i],
                1e-18);
  expected.pose_covariance_diagonal = data.truth.pose_covariance_diagonal;
  expect_same_truth(data.truth, expected);
  std::filesystem::remove_all(dir);
}

TEST(Sequence, SimulateWritesAPresetDrive) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("relief_sim_simulate_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  SimulateOptions options;
  options.scene = "trench";
  options.sensor = "os1-64-512";
  options.trajectory.frames = 3;
  simulate_sequence(dir, options);
  const SequenceData data = read_sequence(dir);
  EXPECT_EQ(data.clouds.size(), 3u);
  EXPECT_EQ(data.truth.scene, "trench");
  EXPECT_EQ(data.truth.truth.trenches.size(), 1u);
  EXPECT_GT(data.clouds[0].size(), 4u * 10000);
  // A shorter sequence written over it leaves no stale frames behind.
  options.trajectory.frames = 2;
  simulate_sequence(dir, options);
  EXPECT_EQ(read_sequence(dir).clouds.size(), 2u);
  std::filesystem::remove_all(dir);
  EXPECT_THROW(read_sequence(dir), Error);
}

// Issue 15, item 10: simulate_sequence writes a part of the drive at a time (so that
// `--frames 2000000000` writes frames instead of filling memory with poses). Across a part's
// boundary the files are those of the whole drive made at once.
TEST(Sequence, SimulatePartByPartWritesTheWholeDrive) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("relief_sim_parts_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  SimulateOptions options;
  options.scene = "flat";
  options.sensor = "vlp16";
  options.trajectory.frames = 258;  // a part is 256 frames
  options.trajectory.position_sigma = 0.01;
  options.trajectory.noise_seed = 5;
  options.trajectory.glitch_frame = 257;
  simulate_sequence(dir, options);
  const Trajectory whole = make_trajectory(Scene::preset("flat", options.seed), options.trajectory);
  std::vector<Eigen::Isometry3d> reported;
  for (const Pose& pose : whole.poses) reported.push_back(pose.T_world_sensor);
  std::ifstream poses(dir / "poses.txt"), true_poses(dir / "poses_true.txt");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(poses), {}), io::format_poses(reported));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(true_poses), {}), io::format_poses(whole.true_poses));
  EXPECT_TRUE(std::filesystem::exists(dir / "velodyne" / "000257.bin"));
  EXPECT_FALSE(std::filesystem::exists(dir / "velodyne" / "000258.bin"));
  const Trajectory tail = make_trajectory_part(Scene::preset("flat", options.seed), options.trajectory, 256, 10);
  ASSERT_EQ(tail.poses.size(), 2u);
  EXPECT_TRUE(tail.poses[1].T_world_sensor.isApprox(whole.poses[257].T_world_sensor, 0));
  std::filesystem::remove_all(dir);
}
#endif

}  // namespace
}  // namespace relief::sim
