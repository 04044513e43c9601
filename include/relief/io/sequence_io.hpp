#pragma once
// Sequences in the KITTI odometry layout: velodyne/NNNNNN.bin (or *.pcd / *.ply) and poses.txt.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace relief::io {

// KITTI odometry poses: 12 numbers per line, row-major 3x4 T_world_sensor. Throws relief::Error
// with the file name and line number of a malformed line (wrong count, non-numbers, non-finite
// values, a rotation that is not orthonormal).
std::vector<Eigen::Isometry3d> read_poses(const std::filesystem::path& path);
std::vector<Eigen::Isometry3d> parse_poses(const std::string& text, const std::string& name);
void write_poses(const std::filesystem::path& path, const std::vector<Eigen::Isometry3d>& poses);
// The lines write_poses writes, for a file written a part at a time.
std::string format_poses(const std::vector<Eigen::Isometry3d>& poses);

// Seconds between the frames of a sequence folder, which carries no stamps: KITTI's 10 Hz.
// `relief detect --sequence` stamps frame i at i times this.
inline constexpr double kSequenceFramePeriod = 0.1;

// The cloud files of a sequence in name order: DIR/velodyne/*.bin, *.pcd, *.ply if that folder
// exists, else DIR/*.bin, *.pcd, *.ply. Throws relief::Error when there are none.
std::vector<std::filesystem::path> list_sequence_clouds(const std::filesystem::path& dir);

// A sequence folder's clouds (list_sequence_clouds) and their poses from DIR/poses.txt, one
// line per cloud in the same order: a different count throws relief::Error naming poses.txt
// (with more poses than clouds, which scan goes with which is a guess).
struct SequenceFiles {
  std::vector<std::filesystem::path> clouds;
  std::vector<Eigen::Isometry3d> poses;
};
SequenceFiles read_sequence_files(const std::filesystem::path& dir);

}  // namespace relief::io
