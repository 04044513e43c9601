// Finding the scans of a sequence directory (KITTI odometry layout or a flat folder).
#include <algorithm>
#include <string>
#include <system_error>
#include <vector>

#include "io/io_error.hpp"
#include "relief/io/sequence_io.hpp"

namespace relief::io {

namespace {
std::vector<std::filesystem::path> files_with(const std::filesystem::path& dir,
                                              const std::vector<std::string>& extensions) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string ext = it->path().extension().string();
    if (std::find(extensions.begin(), extensions.end(), ext) != extensions.end())
      out.push_back(it->path());
  }
  if (ec) fail(dir.string(), "cannot list directory: " + ec.message());
  // Name order is frame order: KITTI names scans 000000.bin, 000001.bin, ...
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.filename() < b.filename(); });
  return out;
}
}  // namespace

std::vector<std::filesystem::path> list_sequence_clouds(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) fail(dir.string(), "no such directory");
  // The README's promise: velodyne/ may hold .pcd or .ply scans as well as KITTI's .bin.
  const std::vector<std::string> extensions = {".bin", ".pcd", ".ply"};
  const auto velodyne = dir / "velodyne";
  const auto& folder = std::filesystem::is_directory(velodyne, ec) ? velodyne : dir;
  auto files = files_with(folder, extensions);
  if (files.empty()) fail(folder.string(), "no .bin, .pcd or .ply clouds");
  return files;
}

SequenceFiles read_sequence_files(const std::filesystem::path& dir) {
  SequenceFiles out;
  out.clouds = list_sequence_clouds(dir);
  const auto poses_path = dir / "poses.txt";
  out.poses = read_poses(poses_path);
  if (out.poses.size() != out.clouds.size())
    fail(poses_path.string(), std::to_string(out.poses.size()) + " poses for " + std::to_string(out.clouds.size()) +
                                  " clouds; poses.txt needs one line per cloud");
  return out;
}

}  // namespace relief::io
