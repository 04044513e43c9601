// The clustering stage on the device (kernels/cluster.cl): the twin of cluster_cells.
#include <algorithm>

#include "backend/opencl/stages.hpp"
#include "cluster/clustering.hpp"

namespace relief::opencl {

ClusterStage::ClusterStage(const DeviceQueue& queue) : q_(queue) {
  const cl_program c = queue.program("cluster");
  k_init_ = create_kernel(c, "cluster_init");
  k_merge_ = create_kernel(c, "cluster_merge");
  k_resolve_ = create_kernel(c, "cluster_resolve");
  k_label_ = create_kernel(c, "cluster_label");
  for (Buffer* b : {&parent_, &root_, &size_, &label_}) b->ensure(queue.home(), queue.cells() * sizeof(std::int32_t));
}

void ClusterStage::set_offsets(double radius, double resolution) {
  if (radius == offsets_radius_) return;
  // The half disc of cluster_cells.
  Grid grid;
  grid.resolution = resolution;
  std::vector<cl_int2> list;
  for (const Eigen::Vector2i& o : neighbour_offsets(grid, radius, true)) list.push_back({{o.x(), o.y()}});
  offsets_.ensure(q_.home(), std::max<std::size_t>(1, list.size()) * sizeof(cl_int2));
  q_.write(offsets_, list.data(), list.size() * sizeof(cl_int2));
  offset_count_ = int(list.size());
  offsets_radius_ = radius;
}

std::vector<std::int32_t> ClusterStage::run(const FrameBuffers& buffers, const ClusterConfig& cc, double resolution,
                                            std::vector<std::int32_t>& out_label) {
  const std::size_t cells = q_.cells(), wg = q_.wg();
  set_offsets(cc.radius, resolution);
  set_args(k_init_.get(), buffers.cls.get(), parent_.get(), size_.get());
  q_.launch(k_init_.get(), cells, wg);
  set_args(k_merge_.get(), buffers.cls.get(), parent_.get(), offsets_.get(), offset_count_);
  q_.launch(k_merge_.get(), cells, wg);
  set_args(k_resolve_.get(), buffers.cls.get(), parent_.get(), root_.get(), size_.get());
  q_.launch(k_resolve_.get(), cells, wg);
  const int min_cells = cc.min_cells;
  set_args(k_label_.get(), root_.get(), size_.get(), min_cells, label_.get());
  q_.launch(k_label_.get(), cells, wg);
  // One wait: the labels, and the kept roots read off them in cell order (a list built on the
  // device would need its length read first, a second round trip).
  out_label.resize(cells);
  q_.read(label_, out_label.data(), cells * sizeof(std::int32_t));
  std::vector<std::int32_t> kept;
  for (std::size_t i = 0; i < cells; ++i)
    if (out_label[i] == std::int32_t(i)) kept.push_back(std::int32_t(i));
  return kept;
}

}  // namespace relief::opencl
