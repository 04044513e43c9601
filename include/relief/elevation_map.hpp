#pragma once
// Robot-centric elevation map (paper eqs. 1-2): a square grid aligned with the world, centred
// under the robot, heights measured from world z = height_origin() (0 within 1024 m of the world
// origin). Unknown cells hold NaN.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace relief {

// Layers of a cell. `height` and `variance` are the Kalman state; the others serve the later
// stages and are documented in docs/algorithms.md.
enum class Layer : int {
  height = 0,    // m, fused surface height (NaN: unknown)
  variance,      // m², variance of `height`
  free_height,   // m, lowest height a lidar ray crossed this cell at without a return (NaN: none),
                 // plus mapper.mahalanobis_gate σ of what its pose's noise does to that height
                 // (0 for a pose without covariance); where the cell has a surface, exact only
                 // above it plus mapper.clear_margin and that allowance
  free_crossing,  // m, the same lowest crossing as the rays measured it, without that allowance (NaN:
                  // none): where an edge of free space lies, not a proof. Lowered where the walk
                  // visits a cell for free_height: equal to it for a pose without covariance; with
                  // one, a crossing that could lower no proof may go unrecorded
  offset_x,      // m, mean x of the top-surface points inside the cell, from the cell centre
  offset_y,      // m, same along y
  moment_xx,     // m², mean dx² of those points (dx, dy: offsets from the cell centre), fused as offset_x
  moment_xy,     // m², mean dx·dy
  moment_yy,     // m², mean dy²
  count
};
inline constexpr int kLayerCount = static_cast<int>(Layer::count);

// Far from the world origin a float loses its millimetres (its step is 6 cm at 1e6 m), so float
// coordinates are kept relative to an origin that moves in whole steps of this many metres: within
// a step of it, a float step is at most 2^-13 m (0.12 mm). A power of two, so that every origin is
// exact in double.
inline constexpr double kOriginStep = 1024.0;
// The multiple of kOriginStep nearest `v` (0 for |v| < 512).
double nearest_origin_step(double v);
// How far from the world origin, in cells along x or y, a map may be placed: beyond it a cell
// index is no int (ElevationMap::move_to refuses such a position, and so does Pipeline::detect).
inline constexpr double kAddressableCells = 1e9;

// Cells are addressed by a local index (ix along world x, iy along world y, both in [0, size))
// relative to the map's minimum corner; callers never see the circular buffer's wrapped slots.
class ElevationMap {
 public:
  // Throws relief::Error when resolution or length is not positive and finite, or when the map
  // would exceed `max_cells` cells (a guard against configurations that cannot fit in memory).
  explicit ElevationMap(double resolution = 0.1, double length = 20.0,
                        std::int64_t max_cells = 100'000'000);

  int size() const { return size_; }            // cells per side
  double resolution() const { return resolution_; }
  double length() const { return size_ * resolution_; }

  // World index of the cell at local (0, 0); the map spans size() cells from there along x, y.
  Eigen::Vector2i origin_index() const { return origin_; }
  // World xy of the centre of the map's centre cell.
  Eigen::Vector2d center() const;

  // Recentres the map on the cell that holds `xy` (world frame). Cells that leave the window are
  // cleared, cells that stay keep their values in place: the cost is proportional to the cells
  // that leave, never a copy of the map. Returns the number of cells cleared.
  std::int64_t move_to(const Eigen::Vector2d& xy);

  // World z that the height and free_height layers are measured from: a multiple of
  // kOriginStep, 0 until the robot goes more than kOriginStep away from it.
  double height_origin() const { return height_origin_; }
  // The height origin for a robot at world z: the current one while z is within kOriginStep of
  // it (so that a robot near a step boundary does not move it back and forth), else the multiple
  // of kOriginStep nearest z.
  double height_origin_near(double z) const;
  // Moves the height origin to `origin` (a finite multiple of kOriginStep): the known heights
  // and free heights are re-expressed from it, the variances and offsets stay. O(cells), once per
  // kOriginStep of vertical travel at most. Throws relief::Error for a non-finite origin.
  void set_height_origin(double origin);

  // Local index of the cell holding world xy, or nullopt outside the map.
  std::optional<Eigen::Vector2i> index_of(const Eigen::Vector2d& xy) const;
  // World xy of the centre of local cell (ix, iy).
  Eigen::Vector2d position_of(int ix, int iy) const;

  float at(Layer layer, int ix, int iy) const { return layers_[int(layer)][slot(ix, iy)]; }
  float& at(Layer layer, int ix, int iy) { return layers_[int(layer)][slot(ix, iy)]; }
  bool is_known(int ix, int iy) const { return at(Layer::height, ix, iy) == at(Layer::height, ix, iy); }

  // Copies a layer into `out` (size()*size() floats) in unwrapped row-major order,
  // out[iy * size() + ix], the layout every detection stage works on.
  void copy_layer(Layer layer, float* out) const;
  std::vector<float> layer(Layer layer) const;

  std::int64_t known_cells() const;
  void clear();

  // Storage slot of a local index: the circular buffer keeps world cell (gx, gy) at
  // (gx mod size, gy mod size), so recentring moves no data.
  std::size_t slot(int ix, int iy) const {
    return std::size_t(wrap(origin_.y() + iy)) * size_ + wrap(origin_.x() + ix);
  }
  float* raw(Layer layer) { return layers_[int(layer)].data(); }
  const float* raw(Layer layer) const { return layers_[int(layer)].data(); }

 private:
  int wrap(int g) const {
    const int r = g % size_;
    return r < 0 ? r + size_ : r;
  }
  void clear_world_cell(int gx, int gy);

  double resolution_;
  int size_;
  Eigen::Vector2i origin_{0, 0};
  double height_origin_ = 0;
  std::array<std::vector<float>, kLayerCount> layers_;
};

}  // namespace relief
