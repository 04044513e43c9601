// KITTI odometry poses.txt: one pose a line, the 12 numbers of the row-major 3x4 matrix
// [R | t] = T_world_sensor.
#include <cmath>
#include <string>
#include <vector>

#include "io/file_bytes.hpp"
#include "io/io_error.hpp"
#include "io/text.hpp"
#include "relief/io/sequence_io.hpp"

namespace relief::io {

namespace {
// KITTI's ground truth is printed with 6 significant digits, which leaves |RᵀR - I| near 1e-6;
// 1e-4 accepts that and still rejects a matrix that is not a rotation.
constexpr double orthonormal_tolerance = 1e-4;
}  // namespace

std::vector<Eigen::Isometry3d> parse_poses(const std::string& text, const std::string& name) {
  std::vector<Eigen::Isometry3d> poses;
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tokens;
  std::size_t blank_line = 0;  // first blank line seen; only trailing ones are allowed
  while (lines.next(line)) {
    const std::size_t number = lines.line_number();
    split_tokens(line, tokens);
    if (tokens.empty()) {
      if (blank_line == 0) blank_line = number;
      continue;
    }
    // A blank line inside the file would shift every later pose against its scan.
    if (blank_line != 0) fail_at_line(name, blank_line, "blank line between poses");
    if (tokens.size() != 12)
      fail_at_line(
          name, number,
          "expected 12 numbers (row-major 3x4 pose), found " + std::to_string(tokens.size()));
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 12; ++i) {
      double v = 0.0;
      if (!parse_double(tokens[i], v))
        fail_at_line(name, number, quote_token(tokens[i]) + " is not a number");
      if (!std::isfinite(v)) fail_at_line(name, number, quote_token(tokens[i]) + " is not finite");
      m(i / 4, i % 4) = v;
    }
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    const double error = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (error > orthonormal_tolerance)
      fail_at_line(name, number,
                   "rotation is not orthonormal (max |R^T R - I| = " + format_number(error) + ")");
    if (r.determinant() < 0) fail_at_line(name, number, "rotation is a reflection (det R < 0)");
    Eigen::Isometry3d pose;
    pose.matrix() = m;
    poses.push_back(pose);
  }
  return poses;
}

std::vector<Eigen::Isometry3d> read_poses(const std::filesystem::path& path) {
  return parse_poses(read_file_bytes(path), path.string());
}

void write_poses(const std::filesystem::path& path, const std::vector<Eigen::Isometry3d>& poses) {
  write_file_bytes(path, format_poses(poses));
}

std::string format_poses(const std::vector<Eigen::Isometry3d>& poses) {
  std::string out;
  for (const auto& pose : poses) {
    const Eigen::Matrix4d& m = pose.matrix();
    for (int i = 0; i < 12; ++i) {
      if (i > 0) out += ' ';
      out += format_number(m(i / 4, i % 4));  // shortest text that reads back exactly
    }
    out += '\n';
  }
  return out;
}

}  // namespace relief::io
