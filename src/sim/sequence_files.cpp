// Sequences on disk in the KITTI odometry layout; the point and pose files go through relief::io.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <system_error>
#include <utility>

#include "relief/error.hpp"
#include "relief/io/cloud_io.hpp"
#include "relief/io/sequence_io.hpp"
#include "relief/sim/sequence.hpp"
#include "sim/simulated_drive.hpp"

namespace relief::sim {

namespace {

std::string frame_name(std::size_t frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.bin", frame);
  return name;
}

// Writes a sequence a part of the drive at a time: frames as they are scanned, pose lines
// appended to poses.txt and poses_true.txt, truth.json at the end. Memory stays that of one part.
class SequenceWriter {
 public:
  explicit SequenceWriter(const std::filesystem::path& dir) : dir_(dir), velodyne_(dir / "velodyne") {
    std::error_code error;
    std::filesystem::create_directories(velodyne_, error);
    if (error)
      throw Error("write_sequence: cannot create " + velodyne_.string() + ": " + error.message());
    // Frames left from an earlier, longer sequence would no longer match poses.txt.
    for (const auto& entry : std::filesystem::directory_iterator(velodyne_, error))
      if (entry.is_regular_file() && entry.path().extension() == ".bin")
        std::filesystem::remove(entry.path(), error);
    open(poses_, "poses.txt");
    open(true_poses_, "poses_true.txt");
  }

  void append(const Trajectory& part, const Scanner& scanner, std::uint64_t scan_seed) {
    if (part.true_poses.size() != part.poses.size())
      throw Error("write_sequence: the trajectory has " + std::to_string(part.true_poses.size()) +
                  " true poses but " + std::to_string(part.poses.size()) + " reported poses");
    for (std::size_t k = 0; k < part.true_poses.size(); ++k)
      add(scanner.scan(part.true_poses[k], scan_seed, frames_), part.poses[k], part.true_poses[k]);
  }

  void add(const Scan& scan, const Pose& reported, const Eigen::Isometry3d& true_pose) {
    io::Cloud cloud;
    cloud.fields = {"x", "y", "z", "intensity"};
    cloud.data = scan.xyzi;
    io::write_kitti_bin(velodyne_ / frame_name(frames_++), cloud);
    write(poses_, "poses.txt", io::format_poses({reported.T_world_sensor}));
    write(true_poses_, "poses_true.txt", io::format_poses({true_pose}));
  }

  void finish(const TruthRecord& record) {
    for (auto [file, name] : {std::pair{&poses_, "poses.txt"}, std::pair{&true_poses_, "poses_true.txt"}}) {
      file->close();
      if (!*file) throw Error("write_sequence: " + (dir_ / name).string() + ": write error");
    }
    write_truth_json(dir_ / "truth.json", record);
  }

 private:
  void open(std::ofstream& file, const char* name) {
    file.open(dir_ / name, std::ios::binary | std::ios::trunc);
    if (!file) throw Error("write_sequence: " + (dir_ / name).string() + ": cannot open for writing");
  }
  void write(std::ofstream& file, const char* name, const std::string& text) {
    file << text;
    if (!file) throw Error("write_sequence: " + (dir_ / name).string() + ": write error");
  }

  std::filesystem::path dir_, velodyne_;
  std::ofstream poses_, true_poses_;
  std::size_t frames_ = 0;
};

}  // namespace

void write_sequence(const std::filesystem::path& dir, const Scene& scene, const Scanner& scanner,
                    const Trajectory& trajectory, std::uint64_t scan_seed) {
  SequenceWriter writer(dir);
  writer.append(trajectory, scanner, scan_seed);
  std::optional<Eigen::Matrix<double, 6, 1>> first_covariance;
  if (!trajectory.poses.empty()) first_covariance = trajectory.poses[0].covariance.diagonal();
  writer.finish(drive_truth(scene, scanner.model(), trajectory.poses.size(), trajectory.sensor_height,
                            trajectory.rate_hz, scan_seed, first_covariance));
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
  // Created at the first frame: options that simulate_frames refuses leave no folder behind.
  std::optional<SequenceWriter> writer;
  const TruthRecord record = simulate_frames(options, [&](const Scan& scan, const Pose& reported,
                                                          const Eigen::Isometry3d& true_pose) {
    if (!writer) writer.emplace(dir);
    writer->add(scan, reported, true_pose);
  });
  if (!writer) writer.emplace(dir);
  writer->finish(record);
}

}  // namespace relief::sim
