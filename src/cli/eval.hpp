#pragma once
// Scoring detections against a scene's ground truth (paper Tables 1-3): matching, size errors,
// type success and false obstacles.
#include <map>
#include <string>
#include <vector>

#include "relief/pipeline.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"

namespace relief::cli {

// The boxes of one kind of truth obstacle (GroundTruth::positive_kinds).
struct KindScore {
  int truths = 0, found = 0, hidden = 0;
  std::vector<double> length_err, width_err, height_err;  // |detected - truth|
};

// How far (m) a piece's centre may lie outside the truth's footprint: a cell of spill past a face
// or a rim and the range noise beyond it (docs/evaluation.md, "Scoring").
inline constexpr double kPieceMargin = 0.2;

struct SceneScore {
  std::string type;
  // pieces: detections beside the one matched that lie on a truth obstacle (an obstacle reported
  // in parts); false_obstacles: those that lie on none.
  int truths = 0, found = 0, pieces = 0, false_obstacles = 0;
  // Truth obstacles in range that no return of the drive hit (mark_seen): not in `truths`, since no
  // detector could report them (a low box wholly behind a taller one).
  int hidden = 0;
  std::vector<double> length_err, width_err, height_err, depth_err, span_err;  // |detected - truth|
  std::vector<double> length_rel, width_rel, height_rel, depth_rel, span_rel;  // relative
  // Holes whose floor was not seen report the depth the rays prove, flagged as a lower bound:
  // those are kept apart from depth_err as detected - truth, which must not be positive.
  std::vector<double> depth_bound_excess;
  // Likewise a box's length, width or height that the sensor could not see whole
  // (length_is_lower_bound, width_is_lower_bound, height_is_lower_bound): kept apart from
  // length_err, width_err and height_err.
  std::vector<double> extent_bound_excess;
  // Holes and trenches found: how far the detected near edge's centre lies from the true edge
  // line (m, along the true normal, either way).
  std::vector<double> edge_err;
  std::map<std::string, KindScore> by_kind;  // the positives again, by kind ("" for none given)
  double frame_ms = 0;
  // In a scene without holes or trenches: the holes and trenches reported over all its frames,
  // every one of them false (the score above sees the last frame only). -1 in a scene with any.
  int holes_all_frames = -1;
};

// Matches truth obstacles to detections, each truth and each detection at most once: positives by
// footprint centre within max(0.5 m, half the truth length), the nearest pairs first, truth boxes
// of one kind whose footprints overlap scored as one obstacle (found when one of them is); holes
// and trenches by edge (the detected edge centre within 0.5 m of the truth edge segment, normals
// within 45°), a hole's wrong type taken too so that it is not also false. A truth within
// `radius` of the robot is scored, found when matched with the right type; one farther out is
// not scored, but its match is not false either. A positive detection that matches no truth is a
// piece when its centre lies within kPieceMargin of a truth box's footprint, else false (as is
// every hole or trench that matches none), wherever it lies. A truth box lower than `min_height`
// (the detector's obstacle threshold) is ground the robot drives over: it is no truth to find,
// and a detection on it is false.
// A truth box of an obstacle whose every box `seen` leaves false (when given, one flag per
// truth.positives) is hidden: counted in `hidden`, not in `truths`.
SceneScore score(const std::string& type, const sim::GroundTruth& truth, const FrameResult& result,
                 const Eigen::Vector2d& robot_xy, double radius, double min_height = 0,
                 const std::vector<bool>* seen = nullptr);

// Sets seen[t] for each truth box (truth.positives, the truth at the scan's time) that a return of
// `scan` hit: a return off an obstacle or a moving object within kSeenMargin of the box. A box that
// no return of a whole drive hit was out of every ray's sight.
void mark_seen(const sim::GroundTruth& truth, const sim::Scan& scan, const Eigen::Isometry3d& T_world_sensor,
               std::vector<bool>& seen);

// How far (m) a return may lie outside a truth box and still have hit it: four σ of the range
// noise of the noisiest simulated lidar (3 cm) and a little more.
inline constexpr double kSeenMargin = 0.15;

}  // namespace relief::cli
