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
// Nor does a box show where it ends when a nearer obstacle hides what lies beyond that end: the
// cells one or two out show nothing (no return, no ray lower than half the box's height), and the
// line of sight to the box's top over them passes under something else's cells, or they lie off
// the map (a kerb that runs on past it). The extent along that axis is then a lower bound too
// (inclined seed 7: a box 1.25 m long, half of it behind a box 0.95 m tall, reported 0.74 m).
// Where nothing hides the cells beyond, rays would have shown the box going on, and it ends where
// it shows (the far end of a box whose top is in view).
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

namespace {

// What the map shows just beyond one end of a box (`axis`: unit, out of that end; `half`: the
// box's half extent along it, `half_across` across it), one or two cells out, the box's own
// cells passed over: whether it shows where the box ends (a known cell, or a ray that crossed
// lower than half the box's height: the box is not there), and whether the box could go on there
// unseen (a cell that shows nothing, and the line of sight to the box's top over it passes under
// a known cell of something else: a nearer obstacle hides it; or a cell off the map).
struct EndView {
  bool seen = false, hidden = false;
};

EndView view_beyond(const FrameLayers& frame, const std::vector<std::int32_t>& label, std::int32_t root,
                    const PositiveObstacle& box, const Eigen::Vector2d& axis, double half, double half_across) {
  const Grid& grid = frame.grid;
  const double r = grid.resolution;
  const Eigen::Vector2d across(-axis.y(), axis.x());
  const double top = box.center.z() + 0.5 * box.height, low = box.center.z();
  const Eigen::Vector3d sensor = frame.sensor();
  const auto cell_at = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2i c = grid.cell_of(p);
    return grid.contains(c.x(), c.y()) ? grid.index(c.x(), c.y()) : -1;
  };
  // The map's extent, in world xy: a line of sight is looked along only where it crosses the map
  // (a sensor far off it, from a bad pose, would take as many steps as the line is long).
  const Eigen::Vector2d map_lo = grid.origin.cast<double>() * r;
  const Eigen::Vector2d map_hi = map_lo + Eigen::Vector2d::Constant(grid.size * r);
  // Whether something else stands above the line of sight from the sensor to (p, top).
  const auto hidden = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = p - sensor.head<2>();
    double u0 = 0, u1 = 1;  // the part of the line within the map
    for (int a = 0; a < 2; ++a) {
      if (d[a] == 0) continue;
      const double ua = (map_lo[a] - sensor[a]) / d[a], ub = (map_hi[a] - sensor[a]) / d[a];
      u0 = std::max(u0, std::min(ua, ub)), u1 = std::min(u1, std::max(ua, ub));
    }
    if (!(u0 < u1)) return false;
    const int steps = int(std::ceil(2 * (u1 - u0) * d.norm() / r));
    for (int k = 1; k < steps; ++k) {
      const double u = u0 + (u1 - u0) * double(k) / steps;
      const int i = cell_at(sensor.head<2>() + u * d);
      if (i >= 0 && label[i] != root && frame.height[i] >= sensor.z() + u * (top - sensor.z())) return true;
    }
    return false;
  };
  EndView view;
  const int samples = std::max(1, int(std::ceil(2 * half_across / r)));
  for (int s = 0; s <= samples; ++s) {
    const double t = -half_across + 2 * half_across * s / samples;
    for (int out = 1; out <= 2; ++out) {
      const Eigen::Vector2d p = box.center.head<2>() + (half + out * r) * axis + t * across;
      const int j = cell_at(p);
      if (j < 0) {
        view.hidden = true;
        break;
      }
      if (label[j] == root) continue;  // its own spill: one cell farther
      if (!std::isnan(frame.height[j]) || frame.free_height[j] < low) {
        view.seen = true;
        return view;
      }
      view.hidden = view.hidden || hidden(p);
      break;
    }
  }
  return view;
}

}  // namespace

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
    const Eigen::Vector2d along(std::cos(box.yaw), std::sin(box.yaw)), across(-along.y(), along.x());
    box.height_is_lower_bound = above_beams[k];
    // An end that the map does not show, where a nearer obstacle hides what lies beyond it, or the
    // map ends.
    const auto occluded = [&](const Eigen::Vector2d& axis, double half, double half_across) {
      for (const double sign : {1.0, -1.0}) {
        const EndView view = view_beyond(frame, label, roots[k], box, sign * axis, half, half_across);
        if (!view.seen && view.hidden) return true;
      }
      return false;
    };
    box.length_is_lower_bound = occluded(along, 0.5 * box.length, 0.5 * box.width);
    box.width_is_lower_bound = occluded(across, 0.5 * box.width, 0.5 * box.length);
    if (cells[k] == 0 || 2 * high[k] < cells[k]) continue;  // its top in view
    const Eigen::Vector2d to_sensor = sensor.head<2>() - box.center.head<2>();
    // Along the length, the faces across the width's ends show it when the sensor is beyond one,
    // by more than the cell that places it.
    const double beyond = frame.grid.resolution;
    box.length_is_lower_bound |= std::abs(to_sensor.dot(across)) <= 0.5 * box.width + beyond;
    box.width_is_lower_bound |= std::abs(to_sensor.dot(along)) <= 0.5 * box.length + beyond;
  }
}

}  // namespace relief
