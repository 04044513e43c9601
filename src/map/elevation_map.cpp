#include "relief/elevation_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "relief/error.hpp"

namespace relief {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
}

ElevationMap::ElevationMap(double resolution, double length, std::int64_t max_cells)
    : resolution_(resolution) {
  if (!(std::isfinite(resolution) && resolution > 0))
    throw Error("map.resolution must be positive and finite, got " + std::to_string(resolution));
  if (!(std::isfinite(length) && length > 0))
    throw Error("map.length must be positive and finite, got " + std::to_string(length));
  const double cells = std::max(1.0, std::round(length / resolution));
  if (cells * cells > double(max_cells) || cells > 1e6) {
    std::ostringstream s;
    s << "map.length: a " << length << " m map at " << resolution << " m needs " << cells * cells
      << " cells, more than the limit of " << max_cells;
    throw Error(s.str());
  }
  size_ = int(cells);
  for (auto& l : layers_) l.assign(std::size_t(size_) * size_, kNaN);
  origin_ = Eigen::Vector2i(-size_ / 2, -size_ / 2);
}

double nearest_origin_step(double v) { return kOriginStep * std::round(v / kOriginStep); }

double ElevationMap::height_origin_near(double z) const {
  return std::abs(z - height_origin_) <= kOriginStep ? height_origin_ : nearest_origin_step(z);
}

void ElevationMap::set_height_origin(double origin) {
  if (!std::isfinite(origin)) throw Error("ElevationMap::set_height_origin: origin is not finite");
  if (origin == height_origin_) return;
  // In double, then rounded once: NaN (unknown, no free height) stays NaN.
  const double shift = height_origin_ - origin;
  for (Layer layer : {Layer::height, Layer::free_height, Layer::free_crossing})
    for (float& h : layers_[int(layer)]) h = float(double(h) + shift);
  height_origin_ = origin;
}

Eigen::Vector2d ElevationMap::center() const { return position_of(size_ / 2, size_ / 2); }

std::int64_t ElevationMap::move_to(const Eigen::Vector2d& xy) {
  if (!xy.allFinite()) throw Error("ElevationMap::move_to: position is not finite");
  const double limit = kAddressableCells * resolution_;
  if (std::abs(xy.x()) > limit || std::abs(xy.y()) > limit)
    throw Error("ElevationMap::move_to: position beyond the addressable range (|x|,|y| > 1e9 cells)");
  const Eigen::Vector2i center_cell(int(std::floor(xy.x() / resolution_)),
                                    int(std::floor(xy.y() / resolution_)));
  const Eigen::Vector2i new_origin = center_cell - Eigen::Vector2i(size_ / 2, size_ / 2);
  const Eigen::Vector2i shift = new_origin - origin_;
  if (shift.isZero()) return 0;
  std::int64_t cleared = 0;
  if (std::abs(shift.x()) >= size_ || std::abs(shift.y()) >= size_) {
    cleared = known_cells();
    clear();
    origin_ = new_origin;
    return cleared;
  }
  // Columns (world gx) that leave the window along x, over every row of the old window; then
  // rows that leave along y, over the columns that stayed. Each leaving cell is touched once.
  const int gx_lo = origin_.x(), gy_lo = origin_.y();
  const auto leaving = [&](int lo, int s, int g) { return s > 0 ? g < lo + s : g >= lo + size_ + s; };
  for (int dx = 0; dx < std::abs(shift.x()); ++dx) {
    const int gx = shift.x() > 0 ? gx_lo + dx : gx_lo + size_ - 1 - dx;
    for (int gy = gy_lo; gy < gy_lo + size_; ++gy) {
      cleared += (layers_[0][std::size_t(wrap(gy)) * size_ + wrap(gx)] ==
                  layers_[0][std::size_t(wrap(gy)) * size_ + wrap(gx)]);
      clear_world_cell(gx, gy);
    }
  }
  for (int dy = 0; dy < std::abs(shift.y()); ++dy) {
    const int gy = shift.y() > 0 ? gy_lo + dy : gy_lo + size_ - 1 - dy;
    for (int gx = gx_lo; gx < gx_lo + size_; ++gx) {
      if (shift.x() != 0 && leaving(gx_lo, shift.x(), gx)) continue;  // cleared above
      cleared += (layers_[0][std::size_t(wrap(gy)) * size_ + wrap(gx)] ==
                  layers_[0][std::size_t(wrap(gy)) * size_ + wrap(gx)]);
      clear_world_cell(gx, gy);
    }
  }
  origin_ = new_origin;
  return cleared;
}

void ElevationMap::clear_world_cell(int gx, int gy) {
  const std::size_t s = std::size_t(wrap(gy)) * size_ + wrap(gx);
  for (auto& l : layers_) l[s] = kNaN;
}

std::optional<Eigen::Vector2i> ElevationMap::index_of(const Eigen::Vector2d& xy) const {
  if (!xy.allFinite()) return std::nullopt;
  const double fx = std::floor(xy.x() / resolution_) - origin_.x();
  const double fy = std::floor(xy.y() / resolution_) - origin_.y();
  if (fx < 0 || fy < 0 || fx >= size_ || fy >= size_) return std::nullopt;
  return Eigen::Vector2i(int(fx), int(fy));
}

Eigen::Vector2d ElevationMap::position_of(int ix, int iy) const {
  return {(origin_.x() + ix + 0.5) * resolution_, (origin_.y() + iy + 0.5) * resolution_};
}

void ElevationMap::copy_layer(Layer layer, float* out) const {
  const std::vector<float>& l = layers_[int(layer)];
  const int ox = wrap(origin_.x());
  // Each row is at most two contiguous runs in storage: [ox, size) then [0, ox).
  for (int iy = 0; iy < size_; ++iy) {
    const float* row = l.data() + std::size_t(wrap(origin_.y() + iy)) * size_;
    float* dst = out + std::size_t(iy) * size_;
    std::copy(row + ox, row + size_, dst);
    std::copy(row, row + ox, dst + (size_ - ox));
  }
}

std::vector<float> ElevationMap::layer(Layer layer) const {
  std::vector<float> out(std::size_t(size_) * size_);
  copy_layer(layer, out.data());
  return out;
}

std::int64_t ElevationMap::known_cells() const {
  return std::count_if(layers_[0].begin(), layers_[0].end(), [](float h) { return h == h; });
}

void ElevationMap::clear() {
  for (auto& l : layers_) std::fill(l.begin(), l.end(), kNaN);
}

}  // namespace relief
