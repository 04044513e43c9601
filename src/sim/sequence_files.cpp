// Sequences on disk in the KITTI odometry layout; the point and pose files go through relief::io.
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "relief/error.hpp"
#include "relief/io/cloud_io.hpp"
#include "relief/io/sequence_io.hpp"
#include "relief/sim/sequence.hpp"

namespace relief::sim {

namespace {

std::string frame_name(std::size_t frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.bin", frame);
  return name;
}

}  // namespace

void write_sequence(const std::filesystem::path& dir, const Scene& scene, const Scanner& scanner,
                    const Trajectory& trajectory, std::uint64_t scan_seed) {
  if (trajectory.true_poses.size() != trajectory.poses.size())
    throw Error("write_sequence: the trajectory has " +
                std::to_string(trajectory.true_poses.size()) + " true poses but " +
                std::to_string(trajectory.poses.size()) + " reported poses");
  const std::filesystem::path velodyne = dir / "velodyne";
  std::error_code error;
  std::filesystem::create_directories(velodyne, error);
  if (error)
    throw Error("write_sequence: cannot create " + velodyne.string() + ": " + error.message());

  // Frames left from an earlier, longer sequence would no longer match poses.txt.
  for (const auto& entry : std::filesystem::directory_iterator(velodyne, error))
    if (entry.is_regular_file() && entry.path().extension() == ".bin")
      std::filesystem::remove(entry.path(), error);

  io::Cloud cloud;
  cloud.fields = {"x", "y", "z", "intensity"};
  for (std::size_t frame = 0; frame < trajectory.true_poses.size(); ++frame) {
    cloud.data = scanner.scan(trajectory.true_poses[frame], scan_seed, frame).xyzi;
    io::write_kitti_bin(velodyne / frame_name(frame), cloud);
  }

  std::vector<Eigen::Isometry3d> reported;
  for (const Pose& pose : trajectory.poses) reported.push_back(pose.T_world_sensor);
  io::write_poses(dir / "poses.txt", reported);
  io::write_poses(dir / "poses_true.txt", trajectory.true_poses);

  TruthRecord record;
  // Movers where the last scan saw them (scans are taken at frame / rotation_hz).
  record.truth = trajectory.true_poses.empty()
                     ? scene.truth()
                     : scene.truth_at(double(trajectory.true_poses.size() - 1) /
                                      scanner.model().rotation_hz);
  record.scene = scene.name();
  record.seed = scene.spec().seed;
  record.sensor = scanner.model().name;
  record.sensor_height = trajectory.sensor_height;
  record.scan_seed = scan_seed;
  record.frame_rate = trajectory.rate_hz;
  if (!trajectory.poses.empty())
    for (int i = 0; i < 6; ++i)
      record.pose_covariance_diagonal[i] = trajectory.poses[0].covariance(i, i);
  write_truth_json(dir / "truth.json", record);
}

SequenceData read_sequence(const std::filesystem::path& dir) {
  SequenceData data;
  data.poses = io::read_poses(dir / "poses.txt");
  if (std::filesystem::exists(dir / "poses_true.txt"))
    data.true_poses = io::read_poses(dir / "poses_true.txt");
  for (const auto& path : io::list_sequence_clouds(dir)) {
    io::Cloud cloud = io::read_cloud(path);
    if (cloud.channels() != 4)
      throw Error(path.string() + ": expected x y z intensity, got " +
                  std::to_string(cloud.channels()) + " fields");
    data.clouds.push_back(std::move(cloud.data));
  }
  if (data.clouds.size() != data.poses.size())
    throw Error(dir.string() + ": " + std::to_string(data.clouds.size()) + " clouds but " +
                std::to_string(data.poses.size()) + " poses in poses.txt");
  if (!data.true_poses.empty() && data.true_poses.size() != data.poses.size())
    throw Error(dir.string() + ": poses_true.txt has " + std::to_string(data.true_poses.size()) +
                " poses, poses.txt " + std::to_string(data.poses.size()));
  data.truth = read_truth_json(dir / "truth.json");
  return data;
}

void simulate_sequence(const std::filesystem::path& dir, const SimulateOptions& options) {
  const Scene scene = Scene::preset(options.scene, options.seed);
  LidarModel model = LidarModel::preset(options.sensor);
  if (options.range_sigma) model.range_sigma = *options.range_sigma;
  model.dropout = options.dropout;
  if (options.ego_body) model.body = vehicle_body(options.trajectory.sensor_height);
  const Scanner scanner(scene, model);
  write_sequence(dir, scene, scanner, make_trajectory(scene, options.trajectory),
                 options.scan_seed);
}

}  // namespace relief::sim
