// The ground stage on the device (kernels/ground_seed.cl, kernels/ground_fit.cl, kernels/ground.cl):
// segment_ground's steps, its tiles chosen, seeded and fitted by the same shared code.
#include <algorithm>
#include <array>
#include <cmath>

#include "backend/opencl/layouts.hpp"
#include "backend/opencl/stages.hpp"

namespace relief::opencl {

GroundStage::GroundStage(const DeviceQueue& queue) : q_(queue) {
  const cl_program g = queue.program("ground");
  k_tiles_ = create_kernel(g, "ground_tiles");
  k_blend_ = create_kernel(g, "ground_blend");
  params_.ensure(queue.home(), G_COUNT * sizeof(double));
  ints_.ensure(queue.home(), I_COUNT * sizeof(std::int32_t));
}

void GroundStage::run(const GroundConfig& gc, double gate, const GroundPrior& prior, FrameBuffers& buffers,
                      FrameLayers& frame) {
  const Grid& grid = frame.grid;
  const int n = q_.n();
  const std::size_t cells = q_.cells();
  const int t = std::max(3, int(std::lround(gc.tile_size / grid.resolution)));
  const int nt = (n + t - 1) / t;
  const Eigen::Vector2i robot_cell = grid.cell_of(prior.robot_xy);
  const int rtx = std::clamp(robot_cell.x() / t, 0, nt - 1);
  const int rty = std::clamp(robot_cell.y() / t, 0, nt - 1);
  const int rings = std::max({rtx, rty, nt - 1 - rtx, nt - 1 - rty});
  const Eigen::Vector3d up = prior.up.z() > 0.1 ? prior.up : Eigen::Vector3d::UnitZ();
  const double side = t * grid.resolution;

  const std::size_t tiles = std::size_t(nt) * std::size_t(nt);
  const std::size_t real_size = q_.real_size();
  const BufferHome& home = q_.home();
  tile_plane_.ensure(home, 3 * tiles * real_size);
  tile_flags_.ensure(home, 2 * tiles * sizeof(std::int32_t));
  residual_.ensure(home, tiles * std::size_t(t) * std::size_t(t) * real_size);
  lowest_.ensure(home, tiles * std::size_t(t) * std::size_t(t) * real_size);

  // Both blocks are sent without a wait and live until the finish below (or in_flight's).
  std::array<double, G_COUNT> g{};
  std::array<std::int32_t, I_COUNT> ints{};
  const WritesInFlight in_flight(q_);
  g[G_TH_SEEDS] = gc.th_seeds;
  g[G_TH_DIST] = gc.th_dist;
  g[G_SEED_BAND] = gc.seed_band;
  g[G_MAX_GRADE] = gc.max_grade;
  g[G_ROBOT_X] = prior.robot_xy.x();
  g[G_ROBOT_Y] = prior.robot_xy.y();
  g[G_PRIOR] = gc.min_support * side * side / 12.0;
  g[G_ROBOT_A] = -up.x() / up.z();
  g[G_ROBOT_B] = -up.y() / up.z();
  g[G_ROBOT_C] = prior.base_height;
  g[G_ABOVE] = gc.above_threshold;
  g[G_BELOW] = gc.below_threshold;
  g[G_STEP_RISE] = ground_step_rise(gc, grid.resolution);
  g[G_GATE] = gate;
  q_.write_reals_async(params_, g.data(), g.size());
  ints[I_T] = t;
  ints[I_NT] = nt;
  ints[I_RTX] = rtx;
  ints[I_RTY] = rty;
  ints[I_N_ITER] = gc.n_iter;
  ints[I_N_LPR] = gc.n_lpr;
  ints[I_MIN_SUPPORT] = gc.min_support;
  ints[I_OX] = grid.origin.x();
  ints[I_OY] = grid.origin.y();
  q_.write_async(ints_, ints.data(), sizeof(ints));

  const std::size_t ground_wg = q_.ground_wg();
  for (int k = 0; k <= rings; ++k) {
    set_args(k_tiles_.get(), buffers.height.get(), buffers.variance.get(), params_.get(), ints_.get(), k,
             tile_plane_.get(), tile_flags_.get(), residual_.get(), lowest_.get());
    q_.launch(k_tiles_.get(), std::size_t(k == 0 ? 1 : 8 * k) * ground_wg, ground_wg);
  }
  set_args(k_blend_.get(), buffers.height.get(), buffers.variance.get(), params_.get(), ints_.get(),
           tile_plane_.get(), buffers.ground.get(), buffers.cls.get());
  q_.launch(k_blend_.get(), cells, q_.wg());
  frame.ground.resize(cells);
  frame.cls.resize(cells);
  q_.read(buffers.ground, frame.ground.data(), cells * sizeof(float), false);
  q_.read(buffers.cls, frame.cls.data(), cells, false);
  q_.finish();
}

}  // namespace relief::opencl
