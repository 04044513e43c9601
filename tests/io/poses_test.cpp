#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/io_test_support.hpp"
#include "relief/io/sequence_io.hpp"

namespace relief::io {
namespace {

using test::data_file;
using test::ScratchDir;
using test::throws_error;

const std::string kIdentity = "1 0 0 0 0 1 0 0 0 0 1 0\n";

TEST(Poses, ReadsKittiGroundTruth) {
  const auto poses = read_poses(data_file("kitti_poses.txt"));  // ends with a blank line
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_NEAR(poses[0].translation().norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(poses[1](0, 1), 5.272628e-04);  // row-major: row 0, column 1
  EXPECT_DOUBLE_EQ(poses[1](1, 0), -5.296506e-04);
  EXPECT_DOUBLE_EQ(poses[2].translation().z(), 1.716275);
  EXPECT_DOUBLE_EQ(poses[2].translation().x(), -9.374345e-02);
}

TEST(Poses, WriteThenReadIsExact) {
  ScratchDir dir;
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 20; ++i) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.rotate(Eigen::AngleAxisd(0.1 * i + 1e-9, Eigen::Vector3d(1, 2, 3 + i).normalized()));
    t.pretranslate(Eigen::Vector3d(1e-7 * i, -123456.789 * i, M_PI * i));
    poses.push_back(t);
  }
  write_poses(dir / "poses.txt", poses);
  const auto back = read_poses(dir / "poses.txt");
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i)
    EXPECT_EQ(back[i].matrix(), poses[i].matrix()) << "pose " << i;
}

TEST(Poses, AllowsBlankLinesAtTheEndOnly) {
  EXPECT_EQ(parse_poses(kIdentity + kIdentity + "\n  \n\r\n", "p.txt").size(), 2u);
  EXPECT_EQ(parse_poses("", "p.txt").size(), 0u);
  EXPECT_TRUE(throws_error([] { parse_poses(kIdentity + "\n" + kIdentity, "gap.txt"); },
                           {"gap.txt:2:", "blank"}));
}

TEST(Poses, ErrorsCarryFileAndLine) {
  EXPECT_TRUE(throws_error([] { parse_poses(kIdentity + "1 0 0 0 0 1 0 0 0 0 1\n", "p.txt"); },
                           {"p.txt:2:", "expected 12", "found 11"}));
  EXPECT_TRUE(throws_error(
      [] { parse_poses(kIdentity + kIdentity + "1 0 0 0 0 1 0 0 0 0 1 0 5\n", "p.txt"); },
      {"p.txt:3:", "found 13"}));
  EXPECT_TRUE(throws_error([] { parse_poses("1 0 0 0 0 1 0 0 0 0 1 zero\n", "p.txt"); },
                           {"p.txt:1:", "'zero'"}));
  EXPECT_TRUE(throws_error([] { parse_poses("1 0 0 0 0 1 0 0 0 0 1 1,5\n", "p.txt"); },
                           {"p.txt:1:", "'1,5'"}));
  EXPECT_TRUE(throws_error([] { parse_poses(kIdentity + "1 0 0 nan 0 1 0 0 0 0 1 0\n", "p.txt"); },
                           {"p.txt:2:", "finite"}));
  EXPECT_TRUE(throws_error([] { parse_poses("1 0 0 inf 0 1 0 0 0 0 1 0\n", "p.txt"); },
                           {"p.txt:1:", "finite"}));
  EXPECT_TRUE(
      throws_error([] { parse_poses("1 0 0 1e999 0 1 0 0 0 0 1 0\n", "p.txt"); }, {"p.txt:1:"}));
  EXPECT_TRUE(throws_error([] { parse_poses("2 0 0 0 0 1 0 0 0 0 1 0\n", "p.txt"); },
                           {"p.txt:1:", "orthonormal"}));
  EXPECT_TRUE(throws_error([] { parse_poses("1 0.001 0 0 0 1 0 0 0 0 1 0\n", "p.txt"); },
                           {"p.txt:1:", "orthonormal"}));
  EXPECT_TRUE(throws_error([] { parse_poses("-1 0 0 0 0 1 0 0 0 0 1 0\n", "p.txt"); },
                           {"p.txt:1:", "reflection"}));
  EXPECT_TRUE(throws_error([] { read_poses("/no/such/poses.txt"); }, {"/no/such/poses.txt"}));
}

TEST(Poses, AcceptsRotationsWithinTolerance) {
  // Six significant digits, as KITTI prints them: |RᵀR - I| ~ 1e-6.
  const auto p = parse_poses("0.707107 -0.707107 0 1 0.707107 0.707107 0 2 0 0 1 3\n", "p.txt");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].translation(), Eigen::Vector3d(1, 2, 3));
}

}  // namespace
}  // namespace relief::io
