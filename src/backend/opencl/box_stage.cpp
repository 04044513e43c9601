// The box stage on the device (kernels/side_model.cl, kernels/boxes.cl): the twin of
// fit_positive_obstacles.
#include <algorithm>
#include <cmath>

#include "backend/opencl/layouts.hpp"
#include "backend/opencl/stages.hpp"

namespace relief::opencl {

BoxStage::BoxStage(const DeviceQueue& queue, PrefixSum& prefix_sum) : q_(queue), prefix_sum_(prefix_sum) {
  const cl_program b = queue.program("boxes");
  k_slots_ = create_kernel(b, "box_slots");
  k_count_ = create_kernel(b, "box_count");
  k_scatter_ = create_kernel(b, "box_scatter");
  k_hull_ = create_kernel(b, "box_hull");
  k_estimates_ = create_kernel(b, "box_estimates");
  k_finish_ = create_kernel(b, "box_finish");
  for (Buffer* buffer : {&label_, &slot_of_, &member_rank_, &members_, &member_cluster_})
    buffer->ensure(queue.home(), queue.cells() * sizeof(std::int32_t));
}

std::vector<PositiveObstacle> BoxStage::run(const FrameBuffers& buffers, const FrameLayers& frame,
                                            const std::vector<std::int32_t>& label,
                                            const std::vector<std::int32_t>& cluster_roots) {
  const std::size_t clusters = cluster_roots.size(), cells = q_.cells(), wg = q_.wg();
  if (clusters == 0) return {};
  // What this function sends lives until its one blocking read (the boxes), so nothing waits for
  // it: the labels, the roots and the frame's reals are asynchronous writes.
  const Eigen::Vector3d sensor = frame.sensor();
  const double frame_reals[BOX_FRAME_REALS] = {sensor.x(), sensor.y(), frame.face_band};
  const WritesInFlight in_flight(q_);
  q_.write_async(label_, label.data(), std::min(label.size(), cells) * sizeof(std::int32_t));
  const std::size_t real_size = q_.real_size();
  const BufferHome& home = q_.home();
  for (Buffer* b : {&box_roots_, &member_count_, &member_start_}) b->ensure(home, clusters * sizeof(std::int32_t));
  scratch_.ensure(home, BOX_SCRATCH * cells * real_size);
  out_.ensure(home, BOX_REALS * clusters * real_size);
  cluster_.ensure(home, BOX_CLUSTER_REALS * clusters * real_size);
  frame_reals_.ensure(home, BOX_FRAME_REALS * real_size);
  q_.write_reals_async(frame_reals_, frame_reals, BOX_FRAME_REALS);
  q_.write_async(box_roots_, cluster_roots.data(), clusters * sizeof(std::int32_t));
  q_.fill(member_count_, std::int32_t(0), clusters);
  const int k = int(clusters), ox = frame.grid.origin.x(), oy = frame.grid.origin.y();
  set_args(k_slots_.get(), box_roots_.get(), k, slot_of_.get());
  q_.launch(k_slots_.get(), clusters, wg);
  set_args(k_count_.get(), label_.get(), slot_of_.get(), member_count_.get(), member_rank_.get());
  q_.launch(k_count_.get(), cells, wg);
  prefix_sum_.run(member_count_, member_start_, k);
  set_args(k_scatter_.get(), label_.get(), slot_of_.get(), member_rank_.get(), member_start_.get(), members_.get(),
           member_cluster_.get());
  q_.launch(k_scatter_.get(), cells, wg);
  // The per-cluster passes: one work-item per cluster, each its own work-group (clusters differ
  // wildly in size, and a CPU device runs one work-group per thread). The side model between
  // them runs per member, over every cluster's members at once.
  set_args(k_hull_.get(), k, member_count_.get(), member_start_.get(), members_.get(), buffers.offset_x.get(),
           buffers.offset_y.get(), buffers.height.get(), buffers.ground.get(), ox, oy, scratch_.get(),
           cluster_.get());
  q_.launch(k_hull_.get(), clusters, 1);
  set_args(k_estimates_.get(), k, box_roots_.get(), member_count_.get(), member_start_.get(), members_.get(),
           member_cluster_.get(), label_.get(), buffers.height.get(), buffers.ground.get(), buffers.moment_xx.get(),
           buffers.moment_xy.get(), buffers.moment_yy.get(), ox, oy, scratch_.get(), cluster_.get(),
           frame_reals_.get());
  // Every cluster's members (the labelled cells; at most one work-item per cell).
  const std::size_t members =
      std::size_t(std::count_if(label.begin(), label.begin() + std::ptrdiff_t(std::min(label.size(), cells)),
                                [](std::int32_t l) { return l >= 0; }));
  q_.launch(k_estimates_.get(), members, q_.divergent_wg());
  set_args(k_finish_.get(), k, member_count_.get(), member_start_.get(), scratch_.get(), cluster_.get(), out_.get());
  q_.launch(k_finish_.get(), clusters, 1);
  const std::vector<double> out = q_.read_reals(out_, BOX_REALS * clusters);
  std::vector<PositiveObstacle> boxes(clusters);
  for (std::size_t c = 0; c < clusters; ++c) {
    const double* o = out.data() + BOX_REALS * c;
    PositiveObstacle& box = boxes[c];
    box.center = {o[0], o[1], o[2]};
    box.length = o[3];
    box.width = o[4];
    box.height = o[5];
    box.yaw = std::atan2(o[7], o[6]);  // as fit_box takes it
    for (int j = 0; j < 4; ++j) box.footprint[std::size_t(j)] = {o[8 + 2 * j], o[9 + 2 * j]};
    box.ground_height = o[16];
    box.cells = int(o[17]);
  }
  return boxes;
}

}  // namespace relief::opencl
