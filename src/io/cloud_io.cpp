// read_cloud: the one place that picks a reader from the file name.
#include "relief/io/cloud_io.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include "io/io_error.hpp"

namespace relief::io {

Cloud read_cloud(const std::filesystem::path& path, const ReadLimits& limits) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return read_pcd(path, limits);
  if (ext == ".ply") return read_ply(path, limits);
  if (ext == ".bin") return read_kitti_bin(path, limits);
  fail(path.string(),
       "unknown point-cloud extension " + quote_token(ext) + " (expected .pcd, .ply or .bin)");
}

}  // namespace relief::io
