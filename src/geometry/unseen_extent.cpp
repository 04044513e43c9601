// How much of a box the map can show. A lidar sees an obstacle's top only from above it: where the
// top stands at the sensor's height or higher, no ray reaches it, and all the map holds of the
// obstacle is the faces in view, whose cells stand as high (within the gate in σ of their
// heights). Along an axis of the box, a face parallel to that axis is in view when the sensor
// lies beyond its plane; then the face shows where the obstacle ends along the axis, its far
// corner. Seen face-on (the sensor within the box's slab across the axis), no such face is in
// view, and the extent along the axis is that of the near face's few cells: the obstacle may go
// on behind it to any depth. That extent is a lower bound (a box taller than the sensor, seen
// from the front: docs/evaluation.md, "Boxes taller than the sensor"). The face's plane is placed
// from the map's cells, to about one cell: a sensor less than a cell beyond it may lie on either
// side of the true plane, and sees the face, if at all, edge-on, by returns that show no depth
// (boxes-low seed 8: 3 cm beyond, 4.4 m away, a 0.75 m deep box reported 0.05 m deep).
//
// Nor does a lidar see above its highest beam: at horizontal distance d it reaches up to
// d tan(sensor.top_elevation) over the sensor. An obstacle with a cell that stands that high,
// within the gate in σ of its height, showed all that the beam could show of it there, and may go
// on above (an HDL-64E's +2° reaches 1.9 m at 5 m from 1.73 m up: a 4 m pole there shows 1.9 m of
// it). Its height is a lower bound. An obstacle whose top lies between the highest beam and the
// one below is not flagged: its top is at most a ring spacing above what the map shows, like any
// face's, and the beam above passed over it.
#include <algorithm>
#include <cmath>

#include "pipeline/stages.hpp"

namespace relief {

void mark_unseen_extents(const FrameLayers& frame, double gate, const SensorModel& sensor_model,
                         const std::vector<std::int32_t>& label,
                         const std::vector<std::int32_t>& roots, std::vector<PositiveObstacle>& positives) {
  if (positives.size() != roots.size()) return;  // one box per cluster, in the order of roots
  // Per cluster, its cells and those of them that stand no lower than the sensor, within the gate
  // or within what the rings may pass over: the first beam below the horizontal may point down by
  // as much as the largest angle between beams (sensor.vertical_resolution), and over a top less
  // than that angle times its distance below the sensor it may pass (boxes seed 7: a top 1 cm
  // under a sensor 0.8 m up, 3.6 m away, never hit; a VLP-16's 2° is 0.12 m at 3.5 m). The top is
  // out of view where most do (a pole 0.2 m from a hedge, in one cluster with it, is most of what
  // the sensor saw of neither).
  const Eigen::Vector3d sensor = frame.sensor();
  const double vertical_resolution = sensor_model.vertical_resolution;
  const double top_slope = std::tan(sensor_model.top_elevation);
  std::vector<int> cells(roots.size(), 0), high(roots.size(), 0);
  std::vector<bool> above_beams(roots.size(), false);
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] < 0) continue;
    const auto it = std::lower_bound(roots.begin(), roots.end(), label[i]);
    if (it == roots.end() || *it != label[i]) continue;
    const std::size_t k = std::size_t(it - roots.begin());
    ++cells[k];
    const double d = (frame.grid.center(int(i)) - sensor.head<2>()).norm();
    const double unseen_drop = std::max(gate * std::sqrt(double(frame.variance[i])), vertical_resolution * d);
    high[k] += frame.height[i] >= sensor.z() - unseen_drop;
    // Where the cell's top-surface points lie, not its centre: 16.6° up, 5 cm is 1.5 cm of height.
    Eigen::Vector2d returns = frame.grid.center(int(i));
    const Eigen::Vector2d offset(frame.offset_x[i], frame.offset_y[i]);
    if (offset.allFinite()) returns += offset;
    const double beam_top = sensor.z() + (returns - sensor.head<2>()).norm() * top_slope;
    if (frame.height[i] >= beam_top - gate * std::sqrt(double(frame.variance[i]))) above_beams[k] = true;
  }
  for (std::size_t k = 0; k < positives.size(); ++k) {
    PositiveObstacle& box = positives[k];
    box.length_is_lower_bound = box.width_is_lower_bound = false;
    box.height_is_lower_bound = above_beams[k];
    if (cells[k] == 0 || 2 * high[k] < cells[k]) continue;  // its top in view
    const Eigen::Vector2d along(std::cos(box.yaw), std::sin(box.yaw)), across(-along.y(), along.x());
    const Eigen::Vector2d to_sensor = sensor.head<2>() - box.center.head<2>();
    // Along the length, the faces across the width's ends show it when the sensor is beyond one,
    // by more than the cell that places it.
    const double beyond = frame.grid.resolution;
    box.length_is_lower_bound = std::abs(to_sensor.dot(across)) <= 0.5 * box.width + beyond;
    box.width_is_lower_bound = std::abs(to_sensor.dot(along)) <= 0.5 * box.length + beyond;
  }
}

}  // namespace relief
