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
    io::Cloud cloud;
    cloud.fields = {"x", "y", "z", "intensity"};
    for (std::size_t k = 0; k < part.true_poses.size(); ++k, ++frames_) {
      cloud.data = scanner.scan(part.true_poses[k], scan_seed, frames_).xyzi;
      io::write_kitti_bin(velodyne_ / frame_name(frames_), cloud);
    }
    std::vector<Eigen::Isometry3d> reported;
    for (const Pose& pose : part.poses) reported.push_back(pose.T_world_sensor);
    write(poses_, "poses.txt", io::format_poses(reported));
    write(true_poses_, "poses_true.txt", io::format_poses(part.true_poses));
    if (!first_covariance_ && !part.poses.empty()) first_covariance_ = part.poses[0].covariance.diagonal();
    sensor_height_ = part.sensor_height;
    rate_hz_ = part.rate_hz;
  }

  void finish(const Scene& scene, const Scanner& scanner, std::uint64_t scan_seed) {
    for (auto [file, name] : {std::pair{&poses_, "poses.txt"}, std::pair{&true_poses_, "poses_true.txt"}}) {
      file->close();
      if (!*file) throw Error("write_sequence: " + (dir_ / name).string() + ": write error");
    }
    const TruthRecord record = drive_truth(scene, scanner.model(), frames_, sensor_height_, rate_hz_, scan_seed,
                                           first_covariance_);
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
  std::optional<Eigen::Matrix<double, 6, 1>> first_covariance_;
  double sensor_height_ = 0.8, rate_hz_ = 10;
};

}  // namespace

void write_sequence(const std::filesystem::path& dir, const Scene& scene, const Scanner& scanner,
                    const Trajectory& trajectory, std::uint64_t scan_seed) {
  SequenceWriter writer(dir);
  writer.append(trajectory, scanner, scan_seed);
  writer.finish(scene, scanner, scan_seed);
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
  const Scanner scanner(scene, simulated_lidar(options));
  // A part at a time: `relief simulate --frames 2000000000` made every pose before the first
  // frame (8 GB in 60 s); now frames reach the disk from the start and memory stays flat.
  constexpr int kPart = 256;
  make_trajectory_part(scene, options.trajectory, 0, 0);  // checks the options before writing
  SequenceWriter writer(dir);
  for (int first = 0; first < options.trajectory.frames; first += kPart)
    writer.append(make_trajectory_part(scene, options.trajectory, first, kPart), scanner, options.scan_seed);
  writer.finish(scene, scanner, options.scan_seed);
}

}  // namespace relief::sim
