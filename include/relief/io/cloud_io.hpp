#pragma once
// Point-cloud files: PCD (ascii, binary, binary_compressed), PLY (ascii, binary little/big
// endian, any extra properties) and KITTI .bin. Part of relief::io, not of the core library.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "relief/config.hpp"
#include "relief/point_cloud.hpp"

namespace relief::io {

// What a reader accepts, checked against the header (or the file size) before the points are
// allocated. The default is relief::Config's input.max_points (`relief ... --max-points`).
struct ReadLimits {
  std::size_t max_points = static_cast<std::size_t>(InputConfig{}.max_points);
};
// Values per point (the PCD COUNTs summed, or a PLY vertex's properties). PCL's widest standard
// point type, ESF, has 640; a header that claims more is refused before any is laid out.
inline constexpr std::size_t kMaxValuesPerPoint = 4096;

// Points as interleaved floats: x y z first, then any extra fields the file had, in file order.
struct Cloud {
  std::vector<std::string> fields{"x", "y", "z"};
  std::vector<float> data;  // size() * fields.size() floats
  // PCD's VIEWPOINT, tx ty tz qw qx qy qz: where the frame of the points lies. `relief detect
  // --map` writes the map's coordinates relative to its translation, so that float32 keeps its
  // millimetres far from the world origin (docs/json.md, "The map PCD"). `relief detect` ignores
  // it in the clouds it reads: poses come from poses.txt or --pose. PLY and KITTI files have
  // none; their writers drop it.
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};

  std::size_t channels() const { return fields.size(); }
  std::size_t size() const { return fields.empty() ? 0 : data.size() / fields.size(); }
  PointCloudView view() const { return {data.data(), size(), channels() * sizeof(float)}; }
};

// Reads by extension (.pcd, .ply, .bin). Throws relief::Error naming the file and the position
// (line or byte offset) of any problem; never allocates from a size the file declares before
// checking it against the file's real size and against `limits`.
Cloud read_cloud(const std::filesystem::path& path, const ReadLimits& limits = {});
Cloud read_pcd(const std::filesystem::path& path, const ReadLimits& limits = {});
Cloud read_ply(const std::filesystem::path& path, const ReadLimits& limits = {});
Cloud read_kitti_bin(const std::filesystem::path& path, const ReadLimits& limits = {});  // x y z intensity

enum class PcdEncoding { ascii, binary, binary_compressed };
void write_pcd(const std::filesystem::path& path, const Cloud& cloud,
               PcdEncoding encoding = PcdEncoding::binary);
void write_ply(const std::filesystem::path& path, const Cloud& cloud, bool binary = true);
// Writes x y z and the "intensity" field (0 where the cloud has none).
void write_kitti_bin(const std::filesystem::path& path, const Cloud& cloud);

// Parsers over memory, used by the file readers and by the fuzz targets. `name` is used in
// error messages.
Cloud parse_pcd(const std::string& bytes, const std::string& name, const ReadLimits& limits = {});
Cloud parse_ply(const std::string& bytes, const std::string& name, const ReadLimits& limits = {});
Cloud parse_kitti_bin(const std::string& bytes, const std::string& name, const ReadLimits& limits = {});

}  // namespace relief::io
