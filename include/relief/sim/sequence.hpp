#pragma once
// Drives: a robot's trajectory through a Scene, and sequences on disk in the KITTI odometry
// layout with the ground truth beside them:
//   DIR/velodyne/NNNNNN.bin   float32 x y z intensity per point, sensor frame
//   DIR/poses.txt             12 numbers per line, row-major 3x4 T_world_sensor (as reported)
//   DIR/poses_true.txt        the same for the poses the scans were taken from
//   DIR/truth.json            obstacles in the world frame and what made the sequence
// Part of relief::sim. The file functions need relief::io (RELIEF_SIM_WITH_IO is 1 then).
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "relief/pose.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"

namespace relief::sim {

struct TrajectoryOptions {
  std::optional<Eigen::Vector2d> start;  // default: the scene's robot_start
  std::optional<double> yaw;             // default: the scene's robot_yaw
  int frames = 40;
  double rate_hz = 10;         // frames per second (a lidar's rotation rate)
  double speed = 1.0;          // m/s along the heading
  double sensor_height = 0.8;  // m, sensor origin straight above the ground under it
  // The robot stops this far (sensor to the nearest obstacle or hole in its path) and stays.
  double stop_distance = 2.0;
  double corridor_half_width = 0.4;  // m, half the robot's width, for the stop
  // Pose noise: the reported pose is the true one plus Gaussian noise in x y z and in roll,
  // pitch, yaw; its covariance is diag(position_sigma^2 x3, angle_sigma^2 x3).
  double position_sigma = 0;  // m
  double angle_sigma = 0;     // rad
  std::uint64_t noise_seed = 0;
  // A localisation glitch: the reported pose of frame glitch_frame (-1: none) is moved by
  // glitch_offset (world frame, m) and turned by glitch_yaw (rad, about the world z axis
  // through the sensor), on top of the noise above; its covariance does not say so. The scan
  // is still taken from the true pose, and every other frame is as without the glitch.
  int glitch_frame = -1;
  Eigen::Vector3d glitch_offset = Eigen::Vector3d(0, 0, 5);
  double glitch_yaw = 0;
};

struct Trajectory {
  // Where the sensor really is, frame by frame: on the ground, tilted with its slope (pitch
  // and roll from the ground normal under the robot), heading along the drive.
  std::vector<Eigen::Isometry3d> true_poses;
  // What a localiser reports: the true pose plus noise, with the matching covariance and the
  // stamp (frame / rate_hz).
  std::vector<Pose> poses;
  double sensor_height = 0.8;  // m, from the options
  double rate_hz = 10;         // frames per second, from the options
};

// A straight drive from the start along the heading at constant speed, stopping before the
// first obstacle or hole in the corridor (see free_distance). Throws relief::Error naming the
// field for frames < 1 or a non-positive or non-finite rate, speed or height, negative sigma,
// glitch_frame outside [-1, frames) or a non-finite glitch offset or yaw.
Trajectory make_trajectory(const Scene& scene, const TrajectoryOptions& options = {});
// Frames [first, first + count) of make_trajectory(scene, options) (fewer past options.frames),
// the same bit for bit: a long drive is made and written a part at a time.
Trajectory make_trajectory_part(const Scene& scene, const TrajectoryOptions& options, int first, int count);

// How far the robot's centre can move from `start` along `yaw` before its corridor
// (±half_width across the heading, from the centre forward) meets an obstacle footprint (any
// of truth(): boxes, rocks, cars, walls, poles, curbs, hedges) or a hole outline. Movers are
// ignored. Infinity when nothing lies ahead.
double free_distance(const Scene& scene, const Eigen::Vector2d& start, double yaw,
                     double half_width);

// Contents of truth.json.
struct TruthRecord {
  GroundTruth truth;
  std::string scene;
  std::uint64_t seed = 0;                            // of the scene layout
  std::string sensor;                                // LidarModel name
  double sensor_height = 0.8;                        // m
  std::uint64_t scan_seed = 0;                       // of the range noise
  double frame_rate = 10;                            // Hz
  std::array<double, 6> pose_covariance_diagonal{};  // x y z roll pitch yaw, m^2 and rad^2
};

// truth.json text: {"obstacles": [...], "scene", "seed", "sensor", "sensor_height", ...}.
// Obstacles use the detection JSON's names: positive {"type":"positive", "center":[x,y,z],
// "length", "width", "height", "yaw", "footprint":[[x,y] x4], "ground_height"}; negative
// {"type":"negative", "edge_center":[x,y], "edge":[[x,y],[x,y]], "normal_yaw", "edge_width",
// "base_height", "depth"}; trench {"type":"trench", edge fields as negative, "span", "depth"}.
// Numbers are written to round-trip exactly.
std::string truth_to_json(const TruthRecord& record);
// Throws relief::Error naming `name` and the offending field for malformed text.
TruthRecord parse_truth_json(const std::string& text, const std::string& name);
void write_truth_json(const std::filesystem::path& path, const TruthRecord& record);
// Throws relief::Error naming the file when it cannot be read or does not parse.
TruthRecord read_truth_json(const std::filesystem::path& path);

// A sequence read back: reported poses, true poses (empty without poses_true.txt), one cloud of
// interleaved x y z intensity floats per frame, and the truth.
struct SequenceData {
  std::vector<Eigen::Isometry3d> poses;
  std::vector<Eigen::Isometry3d> true_poses;
  std::vector<std::vector<float>> clouds;
  TruthRecord truth;
};

// Scans every frame from its true pose (noise from scan_seed and the frame number, movers where
// they are at frame / model.rotation_hz) and writes the sequence into `dir`. truth.json holds
// scene.truth_at(time of the last frame): the static world and the movers where the last scan
// saw them. `dir` is created if missing; .bin files already in DIR/velodyne are removed
// first, so that the frames always match poses.txt. Throws relief::Error naming the file that
// could not be written.
void write_sequence(const std::filesystem::path& dir, const Scene& scene, const Scanner& scanner,
                    const Trajectory& trajectory, std::uint64_t scan_seed);

// Reads a sequence written by write_sequence (or any KITTI-layout folder with a truth.json).
// Throws relief::Error naming the file for anything missing or malformed, or when the number of
// clouds and poses differ.
SequenceData read_sequence(const std::filesystem::path& dir);

// Everything in one call: a preset scene, a lidar preset and a drive, written to a folder.
struct SimulateOptions {
  std::string scene = "regular";  // a preset_names() entry
  std::uint64_t seed = 0;         // scene layout
  std::string sensor = "os1-64";  // a LidarModel::preset_names() entry
  std::uint64_t scan_seed = 1;
  std::optional<double> range_sigma;  // m; default: the sensor's
  double dropout = 0;
  bool ego_body = false;  // the scans hold vehicle_body(trajectory.sensor_height)
  TrajectoryOptions trajectory;
};
// Frames are made and written a part at a time, so memory does not grow with
// options.trajectory.frames. Throws relief::Error as Scene::preset, LidarModel::preset,
// make_trajectory and write_sequence do.
void simulate_sequence(const std::filesystem::path& dir, const SimulateOptions& options);

// The drive simulate_sequence writes, a frame at a time: `sink` gets each frame's scan, reported
// pose and true pose in order while memory stays that of a part of the drive, and the truth record
// (truth.json) is returned at the end. `relief simulate --bag` writes a bag through it. Throws
// relief::Error as simulate_sequence does, before the first frame for bad options.
using FrameSink = std::function<void(Scan&& scan, const Pose& reported, const Eigen::Isometry3d& true_pose)>;
TruthRecord simulate_frames(const SimulateOptions& options, const FrameSink& sink);

// What simulate_sequence writes, in memory (the Python module's relief.simulate): the same
// scans, poses and truth bit for bit, with no files. Memory grows with the frames.
struct SimulatedSequence {
  Trajectory trajectory;    // true and reported poses
  std::vector<Scan> scans;  // one per frame, taken from trajectory.true_poses
  TruthRecord truth;        // what truth.json holds
};
// Throws relief::Error as simulate_sequence does.
SimulatedSequence simulate(const SimulateOptions& options);

}  // namespace relief::sim
