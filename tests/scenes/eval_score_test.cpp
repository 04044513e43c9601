// relief eval's scoring (src/cli/eval.cpp): each truth and each detection matched at most once,
// truths beyond the radius not scored but not turning their detections false, sizes by kind.
#include <gtest/gtest.h>

#include "cli/eval.hpp"

namespace relief {
namespace {

PositiveObstacle box_at(double x, double y, double length, double width, double height) {
  PositiveObstacle b;
  b.center = {x, y, 0.5 * height};
  b.length = length;
  b.width = width;
  b.height = height;
  return b;
}

TEST(EvalScore, ADetectionBetweenTwoTruthsIsFoundOnceForTheNearerOne) {
  sim::GroundTruth truth;
  truth.add_positive(box_at(4.0, 0, 1.0, 1.0, 0.5), "box");
  truth.add_positive(box_at(4.8, 0, 1.0, 1.0, 0.5), "box");
  FrameResult result;
  result.positives.push_back(box_at(4.3, 0, 1.1, 1.0, 0.5));  // 0.3 m from the first, 0.5 from the second
  const cli::SceneScore s = cli::score("boxes", truth, result, {0, 0}, 8.0);
  EXPECT_EQ(s.truths, 2);
  EXPECT_EQ(s.found, 1);
  EXPECT_EQ(s.false_obstacles, 0);
  ASSERT_EQ(s.length_err.size(), 1u);
  EXPECT_NEAR(s.length_err[0], 0.1, 1e-9);
}

TEST(EvalScore, TwoDetectionsOfTwoTruthsPairNearestFirst) {
  sim::GroundTruth truth;
  truth.add_positive(box_at(4.0, 0, 2.0, 1.0, 0.5), "box");
  truth.add_positive(box_at(5.0, 0, 2.0, 1.0, 0.5), "box");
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
