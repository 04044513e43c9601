#include "ground/ground_segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ground/ground_seed.hpp"

namespace relief {

namespace {

// z = a (x - robot_x) + b (y - robot_y) + c
struct Plane {
  double a = 0, b = 0, c = 0;
};

struct Tile {
  Plane plane;
  bool supported = false;  // fitted to ground cells of its own
  // Rings of tiles since the last supported one on the way out from the robot (0: this one).
  // The robot's own tile counts as supported: the robot stands on the ground.
  int unsupported_rings = 0;
};

struct TileFit {
  const GroundConfig& config;
  const Grid& grid;
  const float* height;
  const float* variance;
  double gate;  // σ (mapper.mahalanobis_gate): ground_on_step
  ground_seed::GroundFitParams params;
  int cells_per_tile;

  // GPF on one segment: candidates are the known cells near the prediction that stand on no step,
  // seeds those around the lowest point representative, then N_iter refits on the candidates
  // within Th_dist of the plane (kernels/ground_seed.cl, kernels/ground_fit.cl: the device's own
  // code). `rings` is how many rings of tiles lie between this one and the nearest supported one
  // (or the robot).
  Tile run(int tx, int ty, const Plane& predicted, int rings) const {
    const int n = grid.size;
    const int x0 = tx * cells_per_tile, y0 = ty * cells_per_tile;
    const int x1 = std::min(n, x0 + cells_per_tile), y1 = std::min(n, y0 + cells_per_tile);
    const int tw = x1 - x0, cells = tw * (y1 - y0);
    // The ground may have changed grade since the last tile that showed it: by max_grade per
    // metre beyond the first tile. A tile that an obstacle covers keeps the band of the ground
    // around it, so the obstacle's top is no candidate (a car's roof, 1.5 m up, never is).
    const double side = cells_per_tile * grid.resolution;
    const double band = config.seed_band + config.max_grade * side * std::max(0, rings - 1);
    // Scratch reused across tiles and frames (one set per thread): no allocation per tile. Each
    // thread_local is looked up once here (in a shared library every use is a call).
    thread_local std::vector<double> residuals_tl, sorted_tl, scratch_tl;
    std::vector<double>& residuals = residuals_tl;
    std::vector<double>& sorted = sorted_tl;
    std::vector<double>& scratch = scratch_tl;
    residuals.assign(std::size_t(cells), std::numeric_limits<double>::quiet_NaN());
    sorted.clear();
    const double rise = ground_step_rise(config, grid.resolution);
    for (int iy = y0; iy < y1; ++iy)
      for (int ix = x0; ix < x1; ++ix) {
        const float h = height[grid.index(ix, iy)];
        if (h != h) continue;
        const double x = ground_seed::ground_cell_center(params.origin_x, ix, params.resolution);
        const double y = ground_seed::ground_cell_center(params.origin_y, iy, params.resolution);
        const double r = h - ground_seed::ground_plane_at(predicted.a, predicted.b, predicted.c, x, y,
                                                          params.robot_x, params.robot_y);
        if (std::abs(r) < band && !ground_seed::ground_on_step(height, variance, n, ix, iy, rise, gate)) {
          residuals[std::size_t((iy - y0) * tw + ix - x0)] = r;
          sorted.push_back(r);
        }
      }
    Tile tile{predicted, false, rings};
    if (int(sorted.size()) < config.min_support) return tile;
    // The lowest point representative, at the level that continues the predicted ground.
    sort_residuals(sorted, scratch);
    const double lpr = ground_seed::seed_lpr(sorted.data(), int(sorted.size()), config.th_seeds, config.n_lpr,
                                             config.min_support);
    double plane[3];
    if (!ground_seed::ground_fit_tile(residuals.data(), height, variance, n, x0, y0, tw, cells, lpr, predicted.a,
                                      predicted.b, params, plane))
      return tile;
    return {{plane[0], plane[1], plane[2]}, true, 0};
  }
};

}  // namespace

void sort_residuals(std::vector<double>& values, std::vector<double>& scratch) {
  const std::size_t m = values.size();
  if (m < 2) return;
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const double lo = *lo_it, span = *hi_it - lo;
  if (!(span > 0)) return;  // all equal
  constexpr int kBuckets = 128;
  const double scale = kBuckets / span;
  // In doubles first: a span so small that the scale overflows puts every value in the last
  // bucket (NaN and inf compare as no smaller), and the insertion pass sorts them there.
  const auto bucket = [&](double x) { return int(std::min(double(kBuckets - 1), (x - lo) * scale)); };
  int start[kBuckets + 1] = {};
  for (const double x : values) ++start[bucket(x) + 1];
  for (int b = 0; b < kBuckets; ++b) start[b + 1] += start[b];
  scratch.resize(m);
  for (const double x : values) scratch[std::size_t(start[bucket(x)]++)] = x;
  for (std::size_t i = 1; i < m; ++i) {  // within each bucket
    const double x = scratch[i];
    std::size_t j = i;
    for (; j > 0 && scratch[j - 1] > x; --j) scratch[j] = scratch[j - 1];
    scratch[j] = x;
  }
  values.swap(scratch);
}

void segment_ground(const GroundConfig& config, const Grid& grid, const float* height, const float* variance,
                    double gate, const GroundPrior& prior, float* ground, CellClass* cls) {
  const int n = grid.size;
  const int t = std::max(3, int(std::lround(config.tile_size / grid.resolution)));
  const int nt = (n + t - 1) / t;
  const Eigen::Vector2i robot_cell = grid.cell_of(prior.robot_xy);
  const int rtx = std::clamp(robot_cell.x() / t, 0, nt - 1);
  const int rty = std::clamp(robot_cell.y() / t, 0, nt - 1);
  const double side = t * grid.resolution;
  const ground_seed::GroundFitParams params{config.th_seeds,
                                            config.th_dist,
                                            gate,
                                            config.min_support * side * side / 12.0,
                                            prior.robot_xy.x(),
                                            prior.robot_xy.y(),
                                            grid.resolution,
                                            grid.origin.x(),
                                            grid.origin.y(),
                                            config.n_iter,
                                            config.min_support};
  const TileFit fitter{config, grid, height, variance, gate, params, t};

  std::vector<Tile> tiles(std::size_t(nt) * nt);
  const Eigen::Vector3d up = prior.up.z() > 0.1 ? prior.up : Eigen::Vector3d::UnitZ();
  const Plane robot_plane{-up.x() / up.z(), -up.y() / up.z(), prior.base_height};
  tiles[std::size_t(rty) * nt + rtx] = fitter.run(rtx, rty, robot_plane, 0);

  // Rings of tiles around the robot's tile; each predicts from its neighbours one ring closer,
  // so the ground follows the terrain outward and never jumps onto obstacles or into holes.
  const int rings = std::max({rtx, rty, nt - 1 - rtx, nt - 1 - rty});
  std::vector<Eigen::Vector2i> ring;
  for (int k = 1; k <= rings; ++k) {
    ring.clear();
    for (int ty = rty - k; ty <= rty + k; ++ty)
      for (int tx = rtx - k; tx <= rtx + k; ++tx)
        if (std::max(std::abs(tx - rtx), std::abs(ty - rty)) == k && tx >= 0 && ty >= 0 &&
            tx < nt && ty < nt)
          ring.emplace_back(tx, ty);
#pragma omp parallel for schedule(dynamic)
    for (std::size_t r = 0; r < ring.size(); ++r) {
      const int tx = ring[r].x(), ty = ring[r].y();
      Plane sum_supported, sum_all;
      int n_supported = 0, n_all = 0;
      int rings = std::numeric_limits<int>::max();
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = tx + dx, ny = ty + dy;
          if (nx < 0 || ny < 0 || nx >= nt || ny >= nt) continue;
          if (std::max(std::abs(nx - rtx), std::abs(ny - rty)) != k - 1) continue;
          const Tile& nb = tiles[std::size_t(ny) * nt + nx];
          Plane& sum = nb.supported ? sum_supported : sum_all;
          sum.a += nb.plane.a;
          sum.b += nb.plane.b;
          sum.c += nb.plane.c;
          (nb.supported ? n_supported : n_all)++;
          rings = std::min(rings, nb.unsupported_rings + 1);
        }
      Plane predicted = n_supported ? sum_supported : sum_all;
      const int used = n_supported ? n_supported : n_all;
      predicted.a /= used;
      predicted.b /= used;
      predicted.c /= used;
      tiles[std::size_t(ty) * nt + tx] = fitter.run(tx, ty, predicted, rings);
    }
  }

  // The ground under every cell and its class (kernels/ground_fit.cl: the device's own code), each
  // column's tiles, weight and offset from the robot made once.
  std::vector<double> planes(3 * tiles.size());
  for (std::size_t k = 0; k < tiles.size(); ++k)
    planes[3 * k] = tiles[k].plane.a, planes[3 * k + 1] = tiles[k].plane.b, planes[3 * k + 2] = tiles[k].plane.c;
  struct Column {
    int tx0, tx1;
    double wx, dx;
  };
  std::vector<Column> columns(static_cast<std::size_t>(n));
  for (int ix = 0; ix < n; ++ix) {
    Column& col = columns[std::size_t(ix)];
    ground_seed::ground_blend_axis(ix, t, nt, &col.tx0, &col.tx1, &col.wx);
    col.dx = ground_seed::ground_cell_center(grid.origin.x(), ix, grid.resolution) - params.robot_x;
  }
  const float above = float(config.above_threshold), below = float(config.below_threshold);
#pragma omp parallel for schedule(static)
  for (int iy = 0; iy < n; ++iy) {
    int ty0, ty1;
    double wy;
    ground_seed::ground_blend_axis(iy, t, nt, &ty0, &ty1, &wy);
    const double dy = ground_seed::ground_cell_center(grid.origin.y(), iy, grid.resolution) - params.robot_y;
    for (int ix = 0; ix < n; ++ix) {
      const Column& col = columns[std::size_t(ix)];
      const int i = grid.index(ix, iy);
      ground[i] =
          float(ground_seed::blended_ground(planes.data(), nt, col.tx0, col.tx1, col.wx, ty0, ty1, wy, col.dx, dy));
      cls[i] = CellClass(ground_seed::ground_class(height[i], variance[i], ground[i], above, below, gate));
    }
  }
}

}  // namespace relief
