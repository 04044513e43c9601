#include <gtest/gtest.h>

#include <cmath>

#include "relief/elevation_map.hpp"
#include "relief/error.hpp"

using relief::ElevationMap;
using relief::Layer;

namespace {
// Writes each cell's world index into the height layer so moves can be checked cell by cell.
void stamp_world_index(ElevationMap& map) {
  for (int iy = 0; iy < map.size(); ++iy)
    for (int ix = 0; ix < map.size(); ++ix)
      map.at(Layer::height, ix, iy) = float((map.origin_index().x() + ix) * 10000 + map.origin_index().y() + iy);
}
void expect_world_index_or_unknown(const ElevationMap& map, const Eigen::Vector2i& old_origin, int size) {
  for (int iy = 0; iy < map.size(); ++iy)
    for (int ix = 0; ix < map.size(); ++ix) {
      const int gx = map.origin_index().x() + ix, gy = map.origin_index().y() + iy;
      const bool stayed = gx >= old_origin.x() && gx < old_origin.x() + size && gy >= old_origin.y() &&
                          gy < old_origin.y() + size;
      const float h = map.at(Layer::height, ix, iy);
      if (stayed)
        EXPECT_EQ(h, float(gx * 10000 + gy)) << ix << "," << iy;
      else
        EXPECT_TRUE(std::isnan(h)) << ix << "," << iy;
    }
}
}  // namespace

TEST(ElevationMap, DefaultsAreTwentyMetresAtTenCentimetres) {
  ElevationMap map;
  EXPECT_EQ(map.size(), 200);
  EXPECT_DOUBLE_EQ(map.resolution(), 0.1);
  EXPECT_EQ(map.known_cells(), 0);
}

TEST(ElevationMap, RejectsBadGeometry) {
  EXPECT_THROW(ElevationMap(0.0, 20.0), relief::Error);
  EXPECT_THROW(ElevationMap(-0.1, 20.0), relief::Error);
  EXPECT_THROW(ElevationMap(0.1, NAN), relief::Error);
  EXPECT_THROW(ElevationMap(0.001, 1000.0, 1'000'000), relief::Error);
}

TEST(ElevationMap, IndexAndPositionAreInverse) {
  ElevationMap map(0.1, 10.0);
  map.move_to({3.27, -1.04});
  for (int ix : {0, 17, 99})
    for (int iy : {0, 45, 99}) {
      const auto index = map.index_of(map.position_of(ix, iy));
      ASSERT_TRUE(index);
      EXPECT_EQ(index->x(), ix);
      EXPECT_EQ(index->y(), iy);
    }
  EXPECT_FALSE(map.index_of({100.0, 0.0}));
  EXPECT_FALSE(map.index_of({NAN, 0.0}));
  // The robot's cell is the centre cell.
  const auto centre = map.index_of({3.27, -1.04});
  ASSERT_TRUE(centre);
  EXPECT_EQ(centre->x(), 50);
  EXPECT_EQ(centre->y(), 50);
}

TEST(ElevationMap, MovingByWholeCellsKeepsStayingCellsAndClearsLeavingOnes) {
  ElevationMap map(0.1, 5.0);
  for (const Eigen::Vector2d& step : {Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d(-0.7, 1.2),
                                     Eigen::Vector2d(2.0, -2.4), Eigen::Vector2d(0.0, 0.1)}) {
    stamp_world_index(map);
    const Eigen::Vector2i old_origin = map.origin_index();
    const std::int64_t cleared = map.move_to(map.center() + step);
    const Eigen::Vector2i shift = map.origin_index() - old_origin;
    const int n = map.size();
    EXPECT_EQ(cleared, std::int64_t(n) * n - std::int64_t(n - std::abs(shift.x())) * (n - std::abs(shift.y())));
    expect_world_index_or_unknown(map, old_origin, n);
  }
}

TEST(ElevationMap, FractionalMovesWithinACellChangeNothing) {
  ElevationMap map(0.1, 4.0);
  map.move_to({0.05, 0.05});
  stamp_world_index(map);
  const Eigen::Vector2i origin = map.origin_index();
  EXPECT_EQ(map.move_to({0.01, 0.09}), 0);
  EXPECT_EQ(map.origin_index(), origin);
  EXPECT_EQ(map.known_cells(), std::int64_t(map.size()) * map.size());
}

TEST(ElevationMap, WrappingManyTimesAroundTheBufferStaysConsistent) {
  ElevationMap map(0.1, 3.0);
  Eigen::Vector2d position(0, 0);
  for (int k = 0; k < 200; ++k) {
    stamp_world_index(map);
    const Eigen::Vector2i old_origin = map.origin_index();
    position += Eigen::Vector2d(0.37, -0.23);  // 200 steps: the buffer wraps about 25 times
    map.move_to(position);
    expect_world_index_or_unknown(map, old_origin, map.size());
    if (HasFailure()) break;
  }
}

TEST(ElevationMap, JumpFartherThanTheMapClearsEverything) {
  ElevationMap map(0.1, 2.0);
  stamp_world_index(map);
  EXPECT_EQ(map.move_to({50.0, 0.0}), 400);
  EXPECT_EQ(map.known_cells(), 0);
}

TEST(ElevationMap, CopyLayerUnwraps) {
  ElevationMap map(0.1, 2.0);
  map.move_to({0.73, 0.41});
  stamp_world_index(map);
  const std::vector<float> out = map.layer(Layer::height);
  for (int iy = 0; iy < map.size(); ++iy)
    for (int ix = 0; ix < map.size(); ++ix)
      EXPECT_EQ(out[std::size_t(iy) * map.size() + ix], map.at(Layer::height, ix, iy));
}

// Issue 15, item 11: float heights 1e6 m up had 6 cm steps; they are kept from a height origin.
TEST(ElevationMap, TheHeightOriginMovesInWholeStepsOnlyWhenTheRobotIsAStepAway) {
  ElevationMap map;
  EXPECT_EQ(map.height_origin(), 0.0);
  EXPECT_EQ(map.height_origin_near(1024.0), 0.0);   // within a step: stays
  EXPECT_EQ(map.height_origin_near(-1024.0), 0.0);
  EXPECT_EQ(map.height_origin_near(1024.5), 1024.0);  // beyond: the nearest multiple
  EXPECT_EQ(map.height_origin_near(1e6 + 0.8), 1000448.0);
  EXPECT_EQ(map.height_origin_near(-1e6), -1000448.0);
  map.set_height_origin(2048);
  EXPECT_EQ(map.height_origin_near(2048 + 1000.0), 2048.0);  // no back and forth near 2560
  EXPECT_EQ(map.height_origin_near(2048 - 1000.0), 2048.0);
  EXPECT_EQ(relief::nearest_origin_step(511.9), 0.0);
  EXPECT_EQ(relief::nearest_origin_step(-511.9), 0.0);
  EXPECT_EQ(relief::nearest_origin_step(1e8), 99999744.0);
}

TEST(ElevationMap, MovingTheHeightOriginReexpressesHeightsAndFreeHeightsOnly) {
  ElevationMap map(0.1, 2.0);
  map.at(Layer::height, 3, 4) = 0.25f;
  map.at(Layer::free_height, 3, 4) = -0.5f;
  map.at(Layer::variance, 3, 4) = 0.01f;
  map.at(Layer::offset_x, 3, 4) = 0.02f;
  map.at(Layer::free_height, 5, 5) = 1.5f;  // a free height without a surface
  map.at(Layer::free_crossing, 5, 5) = 1.25f;
  map.set_height_origin(1e6 - 576);         // a multiple of 1024
  EXPECT_EQ(map.height_origin(), 1e6 - 576);
  EXPECT_NEAR(map.height_origin() + map.at(Layer::height, 3, 4), 0.25, 1e-9);
  EXPECT_NEAR(map.height_origin() + map.at(Layer::free_height, 3, 4), -0.5, 1e-9);
  EXPECT_NEAR(map.height_origin() + map.at(Layer::free_height, 5, 5), 1.5, 1e-9);
  EXPECT_NEAR(map.height_origin() + map.at(Layer::free_crossing, 5, 5), 1.25, 1e-9);
  EXPECT_EQ(map.at(Layer::variance, 3, 4), 0.01f);
  EXPECT_EQ(map.at(Layer::offset_x, 3, 4), 0.02f);
  EXPECT_TRUE(std::isnan(map.at(Layer::height, 5, 5)));
  EXPECT_EQ(map.known_cells(), 1);
  map.set_height_origin(0);  // and back, exactly: the heights were multiples of their float step
  EXPECT_EQ(map.at(Layer::height, 3, 4), 0.25f);
  EXPECT_EQ(map.at(Layer::free_height, 3, 4), -0.5f);
  EXPECT_THROW(map.set_height_origin(NAN), relief::Error);
}
