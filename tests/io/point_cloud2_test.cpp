#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "io/io_test_support.hpp"
#include "relief/io/point_cloud2.hpp"
#include "relief/io/pose_track.hpp"

namespace relief::io {
namespace {

using test::throws_error;

const std::vector<Eigen::Vector3d> kPoints = {{1.5, -2.25, 0.125}, {100.0625, 3.0, -1.75}, {-7.5, 0.5, 2.0}};

// A PointCloud2 as a driver lays it out: `prefix` bytes before x (an intensity, say), the three
// coordinates of `datatype` in the given byte order, padding to point_step, rows padded by
// `row_padding` bytes.
struct Message {
  std::vector<std::uint8_t> bytes;
  PointCloud2Layout layout;
};
Message message(std::uint8_t datatype, bool big_endian, std::uint32_t prefix, std::uint32_t point_step,
                std::uint32_t width, std::uint32_t height, std::uint32_t row_padding,
                const std::vector<Eigen::Vector3d>& points) {
  Message m;
  const std::uint32_t size = datatype == kPointFieldFloat64 ? 8 : 4;
  m.layout.width = width, m.layout.height = height;
  m.layout.is_bigendian = big_endian;
  m.layout.point_step = point_step;
  m.layout.row_step = width * point_step + row_padding;
  m.layout.fields = {{"intensity", 0, kPointFieldFloat32, 1}, {"x", prefix, datatype, 1},
                     {"y", prefix + size, datatype, 1}, {"z", prefix + 2 * size, datatype, 1}};
  m.bytes.assign(std::size_t(m.layout.row_step) * height, 0xAB);
  for (std::uint32_t i = 0; i < width * height; ++i) {
    std::uint8_t* point = m.bytes.data() + (i / width) * m.layout.row_step + (i % width) * point_step;
    for (int c = 0; c < 3; ++c) {
      std::uint8_t b[8];
      if (size == 8) {
        const double v = points[i][c];
        std::memcpy(b, &v, 8);
      } else {
        const float v = float(points[i][c]);
        std::memcpy(b, &v, 4);
      }
      if (big_endian != (std::endian::native == std::endian::big))
        for (std::uint32_t k = 0; k < size / 2; ++k) std::swap(b[k], b[size - 1 - k]);
      std::memcpy(point + prefix + c * size, b, size);
    }
  }
  m.layout.data = m.bytes.data();
  m.layout.data_size = m.bytes.size();
  return m;
}

void expect_points(const PointCloudView& view, const std::vector<Eigen::Vector3d>& points) {
  ASSERT_EQ(view.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float expected = float(points[i][c]);
      if (std::isnan(expected))
        EXPECT_TRUE(std::isnan(view[i][c]));
      else
        EXPECT_EQ(view[i][c], expected) << "point " << i << " coordinate " << c;
    }
}

TEST(PointCloud2, Float32InThisByteOrderIsReadInPlaceAtAnyPointStep) {
  for (std::uint32_t step : {16u, 22u, 48u}) {
    const Message m = message(kPointFieldFloat32, false, 4, step, 3, 1, 0, kPoints);
    std::vector<float> scratch;
    const PointCloudView view = point_cloud2_view(m.layout, scratch);
    EXPECT_EQ(view.data(), m.bytes.data() + 4) << step;  // the message's own bytes
    EXPECT_EQ(view.stride(), step);
    EXPECT_TRUE(scratch.empty());
    expect_points(view, kPoints);
  }
}

TEST(PointCloud2, Float64IsReadInPlaceAndRoundedToFloat) {
  const Message m = message(kPointFieldFloat64, false, 0, 32, 3, 1, 0, kPoints);
  std::vector<float> scratch;
  const PointCloudView view = point_cloud2_view(m.layout, scratch);
  EXPECT_EQ(view.data(), m.bytes.data());
  EXPECT_EQ(view.scalar(), PointScalar::float64);
  expect_points(view, kPoints);
}

TEST(PointCloud2, TheOtherByteOrderAndPaddedRowsAreDecoded) {
  std::vector<float> scratch;
  for (std::uint8_t type : {kPointFieldFloat32, kPointFieldFloat64}) {
    const Message big = message(type, true, 4, 40, 3, 1, 0, kPoints);
    const PointCloudView view = point_cloud2_view(big.layout, scratch);
    EXPECT_EQ(view.data(), scratch.data());
    expect_points(view, kPoints);
  }
  // An organised cloud, 2 rows of 2 with 6 bytes after each row.
  std::vector<Eigen::Vector3d> four = kPoints;
  four.push_back({9, 8, 7});
  const Message rows = message(kPointFieldFloat32, false, 4, 16, 2, 2, 6, four);
  expect_points(point_cloud2_view(rows.layout, scratch), four);
}

TEST(PointCloud2, FieldsInAnotherOrderAreDecoded) {
  Message m = message(kPointFieldFloat32, false, 4, 16, 3, 1, 0, kPoints);
  std::swap(m.layout.fields[1].name, m.layout.fields[2].name);  // y first in memory, then x
  std::vector<float> scratch;
  const PointCloudView view = point_cloud2_view(m.layout, scratch);
  EXPECT_EQ(view[0].x(), float(kPoints[0].y()));
  EXPECT_EQ(view[0].y(), float(kPoints[0].x()));
}

TEST(PointCloud2, NotDenseKeepsItsNaNsForTheMapperToCount) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Eigen::Vector3d> points = {{1, 2, 3}, {nan, nan, nan}, {4, 5, 6}};
  const Message m = message(kPointFieldFloat32, false, 4, 16, 3, 1, 0, points);
  std::vector<float> scratch;
  expect_points(point_cloud2_view(m.layout, scratch), points);
}

TEST(PointCloud2, EmptyCloudIsAnEmptyView) {
  const Message m = message(kPointFieldFloat32, false, 4, 16, 0, 1, 0, {});
  std::vector<float> scratch;
  EXPECT_TRUE(point_cloud2_view(m.layout, scratch).empty());
}

TEST(PointCloud2, MalformedLayoutsAreRefusedNamingTheProblem) {
  std::vector<float> scratch;
  const auto refused = [&](auto change, std::initializer_list<std::string> words) {
    Message m = message(kPointFieldFloat32, false, 4, 16, 3, 1, 0, kPoints);
    change(m.layout);
    return throws_error([&] { point_cloud2_view(m.layout, scratch); }, words);
  };
  EXPECT_TRUE(refused([](PointCloud2Layout& l) { l.fields.erase(l.fields.begin() + 3); }, {"no field 'z'"}));
  EXPECT_TRUE(refused([](PointCloud2Layout& l) { l.fields.push_back({"x", 0, kPointFieldFloat32, 1}); },
                      {"'x' appears twice"}));
  EXPECT_TRUE(refused([](PointCloud2Layout& l) { l.fields[2].datatype = 4; }, {"'y' has datatype 4", "FLOAT32"}));
  EXPECT_TRUE(refused([](PointCloud2Layout& l) { l.fields[1].count = 3; }, {"'x' has count 3"}));
  EXPECT_TRUE(refused([](PointCloud2Layout& l) { l.fields[3].offset = 14; }, {"'z' at offset 14", "point_step 16"}));
  EXPECT_TRUE(refused([](PointCloud2Layout& l) { l.row_step = 40; }, {"row_step 40", "width 3 x point_step 16"}));
  EXPECT_TRUE(refused([](PointCloud2Layout& l) { l.data_size = 47; }, {"47 bytes", "need 48"}));
  EXPECT_TRUE(refused([](PointCloud2Layout& l) { l.height = 1u << 30; }, {"bytes of data"}));
}

Eigen::Isometry3d pose(double x, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, 2 * x, 1);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

TEST(PoseTrack, InterpolatesBetweenTheSamplesAroundAStamp) {
  PoseTrack track;
  Eigen::Matrix<double, 6, 6> c0 = Eigen::Matrix<double, 6, 6>::Identity(), c1 = 3 * c0;
  track.add({10.1, pose(1, 0.2), c1});
  track.add({10.0, pose(0, 0.0), c0});  // out of order
  const auto mid = track.at(10.025, 0.1);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->T_world_sensor.translation().x(), 0.25, 1e-9);
  EXPECT_NEAR(mid->T_world_sensor.translation().y(), 0.5, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(mid->T_world_sensor.linear()).angle(), 0.05, 1e-9);
  EXPECT_NEAR((*mid->covariance)(0, 0), 1.5, 1e-9);
  const auto exact = track.at(10.1, 0.1);
  ASSERT_TRUE(exact);
  EXPECT_TRUE(exact->T_world_sensor.isApprox(pose(1, 0.2)));
}

TEST(PoseTrack, NoPoseBeyondTheSamplesOrAcrossAGap) {
  PoseTrack track;
  track.add({0.0, pose(0, 0), std::nullopt});
  track.add({0.1, pose(1, 0), std::nullopt});
  track.add({0.5, pose(2, 0), std::nullopt});
  EXPECT_FALSE(track.at(-0.01, 0.1));  // before the first: no extrapolation
  EXPECT_FALSE(track.at(0.51, 0.1));   // after the last
  EXPECT_FALSE(track.at(0.3, 0.1));    // 0.2 s from either side of the gap
  EXPECT_TRUE(track.at(0.3, 0.2));
  EXPECT_TRUE(track.at(0.05, 0.1));
  EXPECT_FALSE(track.at(0.05, 0.1)->covariance);
  track.drop_before(0.1);
  EXPECT_EQ(track.size(), 2u);
  EXPECT_FALSE(track.at(0.05, 0.1));
}

}  // namespace
}  // namespace relief::io
