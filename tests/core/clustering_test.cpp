#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "cluster/clustering.hpp"
#include "pipeline/stages.hpp"

using namespace relief;

TEST(Clustering, MatchesAFloodFillReferenceWithCanonicalLabels) {
  Grid grid{60, 0.1, {-30, -30}};
  std::mt19937 rng(5);
  std::bernoulli_distribution occupied(0.3);
  for (double radius : {0.1, 0.15, 0.25}) {
    std::vector<std::uint8_t> member(60 * 60);
    for (auto& m : member) m = occupied(rng);
    std::vector<std::int32_t> label;
    const auto roots = cluster_cells(grid, member, radius, 1, label);
    // Reference: flood fill from each unvisited member in index order; its label is the first
    // (smallest) index reached.
    std::vector<std::int32_t> ref(member.size(), -1);
    const int reach = int(radius / 0.1 + 1e-9);
    for (int start = 0; start < int(member.size()); ++start) {
      if (!member[start] || ref[start] >= 0) continue;
      std::vector<int> stack{start};
      ref[start] = start;
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dx = -reach; dx <= reach; ++dx) {
            if ((dx * dx + dy * dy) * 0.01 > radius * radius + 1e-9) continue;
            const int jx = i % 60 + dx, jy = i / 60 + dy;
            if (!grid.contains(jx, jy)) continue;
            const int j = grid.index(jx, jy);
            if (member[j] && ref[j] < 0) {
              ref[j] = start;
              stack.push_back(j);
            }
          }
      }
    }
    EXPECT_EQ(label, ref) << "radius " << radius;
    for (std::int32_t r : roots) EXPECT_EQ(label[r], r);
  }
}

TEST(Clustering, SmallClustersAreDropped) {
  Grid grid{10, 0.1, {0, 0}};
  std::vector<std::uint8_t> member(100, 0);
  member[11] = member[12] = 1;               // two cells
  member[55] = member[56] = member[65] = 1;  // three cells
  std::vector<std::int32_t> label;
  const auto roots = cluster_cells(grid, member, 0.1, 3, label);
  ASSERT_EQ(roots.size(), 1u);
  EXPECT_EQ(roots[0], 55);
  EXPECT_EQ(label[11], -1);
  EXPECT_EQ(label[65], 55);
}

namespace {

// A VLP-16 (rings 2° apart) 0.8 m above flat ground at the world origin, looking along +x at a
// box 0.78 m wide whose near face is 6 m ahead: the ring 5° down hits the face 0.275 m up, the
// next one, 3° down, passes over the face's top edge and hits the 0.45 m top at 6.68 m. Between
// the two no ring falls, and the cells there are unknown.
struct RingScene {
  FrameLayers frame;
  std::vector<std::uint8_t> member;

  RingScene() {
    frame.grid = {100, 0.1, {-10, -50}};  // x from -1 to 9 m, y from -5 to 5 m
    const std::size_t cells = 100 * 100;
    frame.height.assign(cells, NAN);
    frame.variance.assign(cells, 1e-4f);
    frame.free_height.assign(cells, NAN);
    frame.offset_x.assign(cells, 0.f);
    frame.offset_y.assign(cells, 0.f);
    frame.ground.assign(cells, 0.f);
    frame.sensor_height = 0.8;  // the sensor at (0, 0, 0.8)
    member.assign(cells, 0);
  }
  // Cells of the row at world x, from y_min to y_max, with their returns at `x_return`.
  void row(double x, double x_return, float h, bool is_member, double y_min = -0.35, double y_max = 0.35) {
    for (double y = y_min; y < y_max + 0.05; y += 0.1) {
      const Eigen::Vector2i c = frame.grid.cell_of({x, y});
      const int i = frame.grid.index(c.x(), c.y());
      frame.height[i] = h;
      frame.offset_x[i] = float(x_return - frame.grid.center(i).x());
      member[i] = is_member;
    }
  }
  std::size_t clusters(double spacing_deg, double step_ratio = 0.25) const {
    std::vector<std::int32_t> label;
    cluster_cells(frame.grid, member, 0.25, 1, label);
    return join_across_gaps(frame, spacing_deg * std::numbers::pi / 180, 3.0, step_ratio, 1, label).size();
  }
};

RingScene box_face_and_top() {
  RingScene s;
  s.row(6.05, 6.0, 0.275f, true);  // the face, hit at 0.8 - 6 tan 5°
  s.row(6.65, 6.68, 0.45f, true);  // the top, hit at 0.35 / tan 3°
  return s;
}

}  // namespace

TEST(ClusteringRingGaps, TheFaceAndTheTopOfABoxBetweenTwoRingsAreOneCluster) {
  const RingScene s = box_face_and_top();
  EXPECT_EQ(s.clusters(2.0), 1u);
  // A sensor whose rings are 1° apart would have put a ring between them: not one surface.
  EXPECT_EQ(s.clusters(1.0), 2u);
  EXPECT_EQ(s.clusters(0.0), 2u);
}

TEST(ClusteringRingGaps, AGapThatARingCrossedIsNoRingGap) {
  RingScene s;
  s.row(6.05, 6.0, 0.275f, true);   // 5° down
  s.row(6.65, 6.63, 0.685f, true);  // 1° down: the ring 3° down passed between them
  EXPECT_EQ(s.clusters(2.0), 2u);
}

TEST(ClusteringRingGaps, WhatHidesInTheShadowOfTheNearCellIsNotJoined) {
  RingScene s;
  s.row(6.05, 6.0, 0.45f, true);  // the line of sight over it falls to 0.31 m at 7 m
  s.row(7.05, 7.0, 0.3f, true);   // below that line: seen from elsewhere, or not at all
  EXPECT_EQ(s.clusters(2.0), 2u);
}

TEST(ClusteringRingGaps, AFarReturnLowerThanTheNearOneIsAnotherObstacle) {
  RingScene s;
  s.row(6.05, 6.05, 0.45f, true);   // a top 3.3° down
  s.row(7.55, 7.5, 0.381f, true);   // 3.2° down, above that line of sight, but 7 cm lower
  EXPECT_EQ(s.clusters(2.0), 2u);
}

TEST(ClusteringRingGaps, AnObstacleThatShowsBesideTheNearOneIsNotJoined) {
  RingScene s = box_face_and_top();
  s.row(6.65, 6.68, 0.45f, true, -0.95, 0.95);  // the far row reaches 0.6 m past either end
  EXPECT_EQ(s.clusters(2.0), 2u);
}

TEST(ClusteringRingGaps, AGapBehindAClusterThatIsNotJoinedIsNoGapOfTheNearOne) {
  // A low box's top 0.45 m up at 6 m; behind it a second box, whose face is seen just over the
  // first one's top (the rays that graze it hit the face at about the same height) and shows
  // beside it, and whose far end, 7.6 m out, lies within the first box's bearings. The face is a
  // ring gap from the first top's returns but another obstacle (it shows beside it); the far end
  // is a ring gap from the face, not from the first top: the second box is one cluster, the
  // first another.
  RingScene s;
  s.row(6.05, 6.05, 0.45f, true);
  s.row(6.65, 6.65, 0.45f, true, -0.35, 0.95);
  s.row(7.65, 7.65, 0.5f, true, -0.25, 0.25);
  EXPECT_EQ(s.clusters(2.0), 2u);
}

TEST(ClusteringRingGaps, KnownGroundOrFreeSpaceBetweenEndsTheGap) {
  RingScene ground = box_face_and_top();
  ground.row(6.35, 6.35, 0.0f, false);  // ground seen between them: two obstacles
  EXPECT_EQ(ground.clusters(2.0), 2u);

  RingScene free = box_face_and_top();
  for (double y = -0.35; y < 0.4; y += 0.1) {  // a ray crossed below the ground between them
    const Eigen::Vector2i c = free.frame.grid.cell_of({6.35, y});
    free.frame.free_height[std::size_t(free.frame.grid.index(c.x(), c.y()))] = -0.3f;
  }
  EXPECT_EQ(free.clusters(2.0), 2u);
}

TEST(ClusteringRingGaps, ALowTopAndATallerOneBehindItAcrossAGapAreTwoObstacles) {
  // A kerb's top 0.13 m up at 6 m, two cells of unknown, then a top 0.6 m up: within a ring gap
  // (5°) of one straight surface, but a step (0.13 < 0.25 x 0.6), which cells within the radius
  // may not take either (cluster.step_ratio).
  RingScene s;
  s.row(6.05, 6.09, 0.13f, true);
  s.row(6.35, 6.31, 0.6f, true);
  EXPECT_EQ(s.clusters(5.0, 0.0), 1u);  // without the step test
  EXPECT_EQ(s.clusters(5.0, 0.25), 2u);
}

TEST(ClusteringRingGaps, SmallClustersAreDroppedAfterTheJoins) {
  const RingScene s = box_face_and_top();  // 8 cells each
  std::vector<std::int32_t> label;
  cluster_cells(s.frame.grid, s.member, 0.25, 1, label);
  std::vector<std::int32_t> joined = label;
  EXPECT_EQ(join_across_gaps(s.frame, 2.0 * std::numbers::pi / 180, 3.0, 0.25, 10, joined).size(), 1u);
  EXPECT_EQ(join_across_gaps(s.frame, 0.0, 3.0, 0.25, 10, label).size(), 0u);
}

namespace {

// The same sensor, 0.8 m up at the origin, and a box 1.0 m tall whose front face (0.6 m wide) is
// 3 m ahead; 6 m ahead a face 0.7 m tall runs across the view from y = -1.05 to 1.05 m, and the
// box hides its middle: what shows of it are two pieces, y from -1.05 to -0.45 m and from 0.45
// to 1.05 m, with unknown cells between them.
RingScene face_behind_a_box(float near_top = 1.0f, float right_top = 0.7f) {
  RingScene s;
  s.row(3.05, 3.05, near_top, true, -0.25, 0.25);
  s.row(6.05, 6.05, 0.7f, true, -1.05, -0.45);
  s.row(6.05, 6.05, right_top, true, 0.45, 1.05);
  return s;
}

}  // namespace

TEST(ClusteringShadows, TwoPiecesOfAFaceOnEitherSideOfANearerObstaclesShadowAreOneCluster) {
  EXPECT_EQ(face_behind_a_box().clusters(2.0), 2u);
  EXPECT_EQ(face_behind_a_box().clusters(0.0), 2u);  // not a ring gap: no ring spacing needed
  // Without the box, a ray could have reached the gap: two obstacles.
  RingScene open = face_behind_a_box();
  open.row(3.05, 3.05, NAN, false, -0.25, 0.25);
  EXPECT_EQ(open.clusters(2.0), 2u);
}

TEST(ClusteringShadows, ABoxWithinItsNoiseOfTheLineOfSightHidesNothing) {
  // The line of sight to the face's top (0.7 m at 6 m) passes the box 0.75 m up.
  EXPECT_EQ(face_behind_a_box(0.76f).clusters(2.0), 3u);
  EXPECT_EQ(face_behind_a_box(0.85f).clusters(2.0), 2u);
}

TEST(ClusteringShadows, GroundOrFreeSpaceSeenInTheGapEndsIt) {
  RingScene ground = face_behind_a_box();
  ground.row(6.05, 6.05, 0.0f, false, 0.05, 0.05);  // one ground cell seen between the pieces
  EXPECT_EQ(ground.clusters(2.0), 3u);

  RingScene free = face_behind_a_box();
  for (double x = 5.95; x < 6.2; x += 0.1)  // rays crossed the gap and the cells around it low
    for (double y = -0.35; y < 0.4; y += 0.1) {
      const Eigen::Vector2i c = free.frame.grid.cell_of({x, y});
      free.frame.free_height[std::size_t(free.frame.grid.index(c.x(), c.y()))] = 0.1f;
    }
  EXPECT_EQ(free.clusters(2.0), 3u);
  // A crossing beside the line, which the surface may pass around, is no proof.
  RingScene corner = face_behind_a_box();
  const Eigen::Vector2i c = corner.frame.grid.cell_of({6.05, 0.05});
  corner.frame.free_height[std::size_t(corner.frame.grid.index(c.x(), c.y()))] = 0.1f;
  EXPECT_EQ(corner.clusters(2.0), 2u);
}

TEST(ClusteringShadows, PiecesOfDifferentHeightsAreTwoObstacles) {
  // 0.3 m lower: more than a ring step at 6 m (0.21 m for rings 2° apart) and the noise.
  EXPECT_EQ(face_behind_a_box(1.0f, 0.4f).clusters(2.0), 3u);
  EXPECT_EQ(face_behind_a_box(1.0f, 0.6f).clusters(2.0), 2u);
}

TEST(ClusteringShadows, APieceThatReachesNearerThanTheObstacleIsNotBehindIt) {
  // A parked car beside the one ahead, the next car of its row in that one's shadow: the left
  // piece runs from 2.55 m out to the face, nearer than the box at 3 m.
  RingScene s = face_behind_a_box();
  for (double x = 2.55; x < 6.0; x += 0.1) s.row(x, x, 0.7f, true, -1.05, -1.05);
  EXPECT_EQ(s.clusters(2.0), 3u);
}

namespace {

// Obstacle cells on flat ground (ground 0) in a 60 x 60 grid at 0.1 m, clustered as the pipeline
// does before the steps are split (every cell, radius 0.25 m).
struct StepScene {
  FrameLayers frame;
  std::vector<std::uint8_t> member;

  StepScene() {
    frame.grid = {60, 0.1, {0, 0}};
    frame.height.assign(60 * 60, NAN);
    frame.ground.assign(60 * 60, 0.f);
    member.assign(60 * 60, 0);
  }
  void stand(int ix, int iy, float top) {
    const int i = frame.grid.index(ix, iy);
    frame.height[i] = top;
    member[i] = 1;
  }
  // The labels after the split, and the number of clusters.
  std::pair<std::vector<std::int32_t>, std::size_t> split(double ratio = 0.25) const {
    std::vector<std::int32_t> label;
    cluster_cells(frame.grid, member, 0.25, 1, label);
    HeightStepScratch scratch;
    split_at_height_steps(frame, 0.25, ratio, 3, label, scratch);
    std::vector<std::int32_t> roots;
    for (std::size_t i = 0; i < label.size(); ++i)
      if (label[i] == std::int32_t(i)) roots.push_back(std::int32_t(i));
    return {label, roots.size()};
  }
};

}  // namespace

TEST(ClusteringHeightSteps, APoleBesideAKerbIsAnObstacleOfItsOwn) {
  StepScene s;
  for (int ix = 5; ix < 55; ++ix) s.stand(ix, 20, 0.13f), s.stand(ix, 21, 0.13f);  // kerb, 5 m
  for (int ix = 30; ix < 32; ++ix)
    for (int iy = 23; iy < 25; ++iy) s.stand(ix, iy, 2.6f);  // pole 0.2 m beyond the kerb
  const auto [label, clusters] = s.split();
  EXPECT_EQ(clusters, 2u);
  const int pole = s.frame.grid.index(30, 23), kerb = s.frame.grid.index(5, 20);
  EXPECT_EQ(label[pole], pole);
  EXPECT_EQ(label[s.frame.grid.index(31, 24)], pole);
  EXPECT_EQ(label[s.frame.grid.index(30, 21)], kerb);  // the kerb beside the pole stays kerb
  // Without the split (ratio 0) they are one cluster, as the paper's clustering makes them.
  EXPECT_EQ(s.split(0.0).second, 1u);
}

TEST(ClusteringHeightSteps, ACellBetweenAKerbAndAPoleDoesNotChainThem) {
  // A kerb 0.13 m up and a pole 0.2 m beyond it, whose fringe holds a cell 1.0 m up and, beside the
  // kerb, one 0.40 m up: the 0.40 links to the kerb (0.13 > 0.25 x 0.40) and to the 1.0 (0.40 >
  // 0.25 x 1.0), and the 1.0 to the pole. The pole is an obstacle of its own with its fringe, and
  // the kerb keeps its height.
  StepScene s;
  for (int ix = 5; ix < 55; ++ix) s.stand(ix, 20, 0.13f), s.stand(ix, 21, 0.13f);
  s.stand(29, 23, 2.0f), s.stand(30, 23, 2.0f), s.stand(30, 24, 1.0f), s.stand(31, 23, 0.40f);
  const auto [label, clusters] = s.split();
  EXPECT_EQ(clusters, 2u);
  const int pole = s.frame.grid.index(29, 23), kerb = s.frame.grid.index(5, 20);
  EXPECT_EQ(label[s.frame.grid.index(30, 24)], pole);
  EXPECT_EQ(label[s.frame.grid.index(31, 23)], pole);  // the fringe cell goes with the pole
  EXPECT_EQ(label[s.frame.grid.index(31, 21)], kerb);
}

TEST(ClusteringHeightSteps, AFewCellsOfAPoleAreNoFringeOfTheKerbBelowThem) {
  // Two cells of a pole (what the map's edge leaves of it) 0.2 m beyond a kerb: fewer than
  // min_cells (3), but no part of the kerb either.
  StepScene s;
  for (int ix = 5; ix < 55; ++ix) s.stand(ix, 20, 0.13f), s.stand(ix, 21, 0.13f);
  s.stand(30, 23, 2.0f), s.stand(30, 24, 2.1f);
  const auto [label, clusters] = s.split();
  EXPECT_EQ(clusters, 2u);
  const int kerb = s.frame.grid.index(5, 20);
  EXPECT_NE(label[s.frame.grid.index(30, 23)], kerb);
  EXPECT_EQ(label[s.frame.grid.index(30, 23)], label[s.frame.grid.index(30, 24)]);
}

TEST(ClusteringHeightSteps, ACarBesideItsKerbAndTheKerbArePartedWhereverTheyTouch) {
  StepScene s;
  for (int ix = 0; ix < 60; ++ix) s.stand(ix, 10, 0.14f);  // kerb
  for (int ix = 10; ix < 55; ++ix)
    for (int iy = 12; iy < 30; ++iy) s.stand(ix, iy, iy < 14 || ix < 14 || ix > 50 ? 0.9f : 1.45f);  // car
  const auto [label, clusters] = s.split();
  EXPECT_EQ(clusters, 2u);
  for (int ix = 0; ix < 60; ++ix) EXPECT_EQ(label[s.frame.grid.index(ix, 10)], s.frame.grid.index(0, 10)) << ix;
  EXPECT_EQ(label[s.frame.grid.index(54, 29)], s.frame.grid.index(10, 12));
}

TEST(ClusteringHeightSteps, LowFringesOfATallObstacleStayPartOfIt) {
  StepScene s;
  // A box 1.2 m tall with a row of noise spill in front of its face whose few returns came from
  // low on the face, and a rock whose rim stands far lower than its top: each stays whole.
  for (int ix = 10; ix < 20; ++ix) {
    for (int iy = 10; iy < 18; ++iy) s.stand(ix, iy, 1.2f);
    s.stand(ix, 9, 0.2f);
  }
  for (int ix = 35; ix < 47; ++ix)
    for (int iy = 35; iy < 47; ++iy) {
      const double r = std::hypot(ix - 40.5, iy - 40.5);
      if (r <= 6) s.stand(ix, iy, float(r > 4.5 ? 0.08 : 0.6 - 0.04 * r));
    }
  const auto [label, clusters] = s.split();
  EXPECT_EQ(clusters, 2u);
  EXPECT_EQ(label[s.frame.grid.index(15, 9)], label[s.frame.grid.index(15, 15)]);
  EXPECT_EQ(label[s.frame.grid.index(40, 35)], label[s.frame.grid.index(40, 40)]);
}
