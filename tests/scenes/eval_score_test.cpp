// relief eval's scoring (src/cli/eval.cpp): each truth and each detection matched at most once,
// truths beyond the radius not scored but not turning their detections false, sizes by kind,
// overlapping truth boxes of one kind one obstacle, detections left over on a truth its pieces,
// truths that no return hit counted apart.
#include <gtest/gtest.h>

#include <numbers>

#include "cli/eval.hpp"

namespace relief {
namespace {

PositiveObstacle box_at(double x, double y, double length, double width, double height, double yaw = 0) {
  PositiveObstacle b;
  b.center = {x, y, 0.5 * height};
  b.length = length;
  b.width = width;
  b.height = height;
  b.yaw = yaw;
  return b;
}

TEST(EvalScore, ADetectionBetweenTwoTruthsIsFoundOnceForTheNearerOne) {
  sim::GroundTruth truth;
  truth.add_positive(box_at(4.0, 0, 1.0, 0.6, 0.5), "box");
  truth.add_positive(box_at(4.0, 0.8, 1.0, 0.6, 0.5), "box");  // 0.2 m apart
  FrameResult result;
  result.positives.push_back(box_at(4.0, 0.35, 1.1, 0.6, 0.5));  // 0.35 m from the first, 0.45 from the second
  const cli::SceneScore s = cli::score("boxes", truth, result, {0, 0}, 8.0);
  EXPECT_EQ(s.truths, 2);
  EXPECT_EQ(s.found, 1);
  EXPECT_EQ(s.false_obstacles, 0);
  ASSERT_EQ(s.length_err.size(), 1u);
  EXPECT_NEAR(s.length_err[0], 0.1, 1e-9);
}

TEST(EvalScore, TwoDetectionsOfTwoTruthsPairNearestFirst) {
  sim::GroundTruth truth;
  // Their lengths across the line between them: 0.2 m apart.
  const double across = -std::numbers::pi / 2;
  truth.add_positive(box_at(4.0, 0, 2.0, 0.8, 0.5, across), "box");
  truth.add_positive(box_at(5.0, 0, 2.0, 0.8, 0.5, across), "box");
  FrameResult result;
  // The detection at 4.55 is the first truth's nearest (0.55 m) but nearer still to the second
  // (0.45 m); the one at 3.4 is within reach of the first truth only. Taking truths in order would
  // give 4.55 to the first and leave the second unmatched and 3.4 false.
  result.positives.push_back(box_at(4.55, 0, 2.0, 1.0, 0.5));
  result.positives.push_back(box_at(3.4, 0, 2.0, 1.0, 0.5));
  const cli::SceneScore s = cli::score("boxes", truth, result, {0, 0}, 8.0);
  EXPECT_EQ(s.found, 2);
  EXPECT_EQ(s.false_obstacles, 0);
}

TEST(EvalScore, ATruthBeyondTheRadiusIsNotScoredAndItsDetectionIsNotFalse) {
  sim::GroundTruth truth;
  truth.add_positive(box_at(9.0, 0, 4.5, 1.8, 1.5), "car");  // centre 9 m out, its near end at 6.75 m
  FrameResult result;
  result.positives.push_back(box_at(7.6, 0, 1.8, 1.8, 1.5));  // its visible near half, inside 8 m
  result.positives.push_back(box_at(3.0, 3.0, 0.5, 0.5, 0.5));  // matches nothing
  const cli::SceneScore s = cli::score("cars", truth, result, {0, 0}, 8.0);
  EXPECT_EQ(s.truths, 0);
  EXPECT_EQ(s.found, 0);
  EXPECT_EQ(s.false_obstacles, 1);
}

TEST(EvalScore, SizesAreKeptPerKind) {
  sim::GroundTruth truth;
  truth.add_positive(box_at(5.0, 0, 4.5, 1.8, 1.5), "car");
  truth.add_positive(box_at(3.0, 4.0, 24.0, 0.3, 0.15), "kerb");
  FrameResult result;
  result.positives.push_back(box_at(5.0, 0.1, 4.4, 1.8, 1.4));
  result.positives.push_back(box_at(3.0, 4.0, 14.0, 0.3, 0.15));
  const cli::SceneScore s = cli::score("cars", truth, result, {0, 0}, 8.0);
  EXPECT_EQ(s.found, 2);
  ASSERT_EQ(s.by_kind.count("car"), 1u);
  const cli::KindScore& car = s.by_kind.at("car");
  EXPECT_EQ(car.truths, 1);
  EXPECT_EQ(car.found, 1);
  ASSERT_EQ(car.height_err.size(), 1u);
  EXPECT_NEAR(car.height_err[0], 0.1, 1e-9);
  EXPECT_NEAR(car.length_err[0], 0.1, 1e-9);
  EXPECT_NEAR(s.by_kind.at("kerb").length_err.at(0), 10.0, 1e-9);
}

TEST(EvalScore, OverlappingBoxesOfOneKindAreOneObstacleFoundByAnyOfThem) {
  sim::GroundTruth truth;
  // A hedge planted as three runs that overlap at the joints, turning 0.2 rad at each.
  truth.add_positive(box_at(3.0, 3.0, 2.0, 0.8, 1.2, 0.0), "hedge");
  truth.add_positive(box_at(4.9, 3.2, 2.0, 0.8, 1.2, 0.2), "hedge");
  truth.add_positive(box_at(6.8, 3.8, 2.0, 0.8, 1.2, 0.4), "hedge");
  // A wall beside the first run, touching it: another kind, another obstacle.
  truth.add_positive(box_at(3.0, 3.6, 2.0, 0.4, 2.5, 0.0), "wall");
  FrameResult result;
  result.positives.push_back(box_at(5.8, 3.5, 4.0, 0.9, 1.2, 0.3));  // the last two runs' box
  const cli::SceneScore s = cli::score("street", truth, result, {0, 0}, 8.0);
  EXPECT_EQ(s.truths, 2);
  EXPECT_EQ(s.found, 1);
  EXPECT_EQ(s.by_kind.at("hedge").truths, 1);
  EXPECT_EQ(s.by_kind.at("hedge").found, 1);
  EXPECT_EQ(s.by_kind.at("wall").found, 0);
  EXPECT_EQ(s.false_obstacles, 0);
}

TEST(EvalScore, ALeftOverDetectionOnATruthIsAPieceAndOneBesideItIsFalse) {
  sim::GroundTruth truth;
  truth.add_positive(box_at(6.0, 3.6, 24.0, 0.15, 0.13), "kerb");
  truth.add_positive(box_at(4.0, -2.0, 1.0, 1.0, 0.05), "box");  // under the threshold: ground
  FrameResult result;
  result.positives.push_back(box_at(4.0, 3.6, 16.0, 0.15, 0.13));   // matched
  result.positives.push_back(box_at(12.5, 3.62, 0.3, 0.1, 0.12));   // on the kerb past the first
  result.positives.push_back(box_at(12.5, 3.8, 0.3, 0.1, 0.12));    // 0.125 m past its side
  result.positives.push_back(box_at(12.5, 4.0, 0.3, 0.1, 0.12));    // 0.325 m past it
  result.positives.push_back(box_at(4.0, -2.0, 1.0, 1.0, 0.11));    // on the low box
  const cli::SceneScore s = cli::score("cars", truth, result, {0, 0}, 8.0, 0.1);
  EXPECT_EQ(s.truths, 1);
  EXPECT_EQ(s.found, 1);
  EXPECT_EQ(s.pieces, 2);
  EXPECT_EQ(s.false_obstacles, 2);
}

TEST(EvalScore, AnExtentFlaggedALowerBoundIsKeptApartFromTheSizes) {
  sim::GroundTruth truth;
  truth.add_positive(box_at(4.0, 0, 1.4, 1.2, 1.0), "box");
  truth.add_positive(box_at(4.0, 3.0, 1.0, 0.8, 0.5), "box");
  FrameResult result;
  result.positives.push_back(box_at(3.45, 0, 1.38, 0.1, 1.0));  // its near face alone
  result.positives.back().width_is_lower_bound = true;
  result.positives.push_back(box_at(4.0, 3.0, 1.02, 0.78, 0.5));
  const cli::SceneScore s = cli::score("boxes", truth, result, {0, 0}, 8.0);
  EXPECT_EQ(s.found, 2);
  EXPECT_EQ(s.length_err.size(), 2u);
  ASSERT_EQ(s.width_err.size(), 1u);
  EXPECT_NEAR(s.width_err[0], 0.02, 1e-9);
  ASSERT_EQ(s.extent_bound_excess.size(), 1u);
  EXPECT_NEAR(s.extent_bound_excess[0], 0.1 - 1.2, 1e-9);
  EXPECT_EQ(s.by_kind.at("box").width_err.size(), 1u);
}

TEST(EvalScore, ATruthThatNoReturnHitIsNeverSeenAndNotMissed) {
  sim::GroundTruth truth;
  truth.add_positive(box_at(4.0, 0, 1.0, 1.0, 1.0), "box");
  truth.add_positive(box_at(6.0, 0, 1.0, 1.0, 0.5), "box");  // behind the first, lower than its top
  truth.add_positive(box_at(4.0, 3.0, 1.0, 1.0, 0.5), "box");
  // Sensor 0.8 m up at the origin; returns off the first box's face, 0.1 m outside the third (range
  // noise), and off the ground under the second, which does not count.
  const Eigen::Isometry3d sensor(Eigen::Translation3d(0, 0, 0.8));
  sim::Scan scan;
  const auto add_return = [&](double x, double y, double z, sim::Surface surface) {
    scan.xyzi.insert(scan.xyzi.end(), {float(x), float(y), float(z - 0.8), 0.5f});
    scan.ring.push_back(0), scan.column.push_back(0), scan.surface.push_back(surface);
  };
  add_return(3.5, 0.1, 0.6, sim::Surface::obstacle);
  add_return(4.0, 2.4, 0.3, sim::Surface::obstacle);
  add_return(6.0, 0.0, 0.0, sim::Surface::terrain);
  std::vector<bool> seen;
  cli::mark_seen(truth, scan, sensor, seen);
  EXPECT_EQ(seen, (std::vector<bool>{true, false, true}));
  FrameResult result;
  result.positives.push_back(box_at(4.0, 0, 1.0, 1.0, 1.0));
  const cli::SceneScore s = cli::score("boxes", truth, result, {0, 0}, 8.0, 0, &seen);
  EXPECT_EQ(s.truths, 2);  // the first, found, and the third, seen and missed
  EXPECT_EQ(s.found, 1);
  EXPECT_EQ(s.hidden, 1);
  EXPECT_EQ(s.by_kind.at("box").hidden, 1);
  // Without the flags every truth in range is scored.
  EXPECT_EQ(cli::score("boxes", truth, result, {0, 0}, 8.0).truths, 3);
}

TEST(EvalScore, AHoleBeyondTheRadiusTakesItsDetection) {
  sim::GroundTruth truth;
  NegativeObstacle pit;
  pit.edge.center = {9.0, 0};
  pit.edge.ends = {Eigen::Vector2d(9.0, 0.5), Eigen::Vector2d(9.0, -0.5)};
  pit.edge.normal_yaw = 0;
  pit.depth = 0.5;
  truth.negatives.push_back(pit);
  FrameResult result;
  NegativeObstacle seen = pit;
  seen.edge.center = {9.1, 0};
  result.negatives.push_back(seen);
  const cli::SceneScore s = cli::score("pits", truth, result, {0, 0}, 8.0);
  EXPECT_EQ(s.truths, 0);
  EXPECT_EQ(s.false_obstacles, 0);
  const cli::SceneScore near = cli::score("pits", truth, result, {2.0, 0}, 8.0);
  EXPECT_EQ(near.truths, 1);
  EXPECT_EQ(near.found, 1);
}

}  // namespace
}  // namespace relief
