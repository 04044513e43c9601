#include <gtest/gtest.h>

#include <string>

#include "io/io_test_support.hpp"
#include "relief/io/cloud_io.hpp"

namespace relief::io {
namespace {

using test::ScratchDir;
using test::throws_error;

TEST(KittiBin, RoundTripsXyzIntensity) {
  ScratchDir dir;
  Cloud cloud;
  cloud.fields = {"x", "y", "z", "intensity"};
  cloud.data = {1.5f, -2.0f, 0.25f, 0.9f, 10, 20, 30, 0};
  write_kitti_bin(dir / "000000.bin", cloud);
  EXPECT_EQ(std::filesystem::file_size(dir / "000000.bin"), 32u);
  const Cloud back = read_kitti_bin(dir / "000000.bin");
  EXPECT_EQ(back.fields, cloud.fields);
  EXPECT_EQ(back.data, cloud.data);
  EXPECT_EQ(read_cloud(dir / "000000.bin").data, cloud.data);
}

TEST(KittiBin, WritesZeroIntensityWhenTheCloudHasNoneAndDropsOtherFields) {
  ScratchDir dir;
  Cloud cloud;
  cloud.fields = {"x", "y", "z", "ring"};
  cloud.data = {1, 2, 3, 7};
  write_kitti_bin(dir / "a.bin", cloud);
  EXPECT_EQ(read_kitti_bin(dir / "a.bin").data, (std::vector<float>{1, 2, 3, 0}));
}

TEST(KittiBin, ReadsTheBytesKittiStores) {
  const float raw[] = {1, 2, 3, 0.5f, -1, -2, -3, 1};
  const Cloud c =
      parse_kitti_bin(std::string(reinterpret_cast<const char*>(raw), sizeof(raw)), "k.bin");
  EXPECT_EQ(c.size(), 2u);
  EXPECT_EQ(c.data, std::vector<float>(raw, raw + 8));
  EXPECT_EQ(parse_kitti_bin("", "empty.bin").size(), 0u);
}

TEST(KittiBin, SizeNotAMultipleOf16IsAnError) {
  EXPECT_TRUE(throws_error([] { parse_kitti_bin(std::string(17, '\0'), "cut.bin"); },
                           {"cut.bin", "byte 16", "17 bytes", "multiple of 16"}));
  EXPECT_TRUE(throws_error([] { parse_kitti_bin(std::string(5, '\0'), "cut.bin"); },
                           {"cut.bin", "byte 0"}));
}

TEST(ReadCloud, ChoosesTheReaderByExtension) {
  ScratchDir dir;
  Cloud cloud;
  cloud.data = {1, 2, 3};
  write_pcd(dir / "UPPER.PCD", cloud);
  EXPECT_EQ(read_cloud(dir / "UPPER.PCD").data, cloud.data);
  EXPECT_TRUE(throws_error([&] { read_cloud(dir / "scan.las"); }, {"scan.las", "'.las'"}));
  EXPECT_TRUE(throws_error([&] { read_cloud(dir / "missing.ply"); }, {"missing.ply"}));
  std::filesystem::create_directory(dir / "folder.pcd");
  EXPECT_TRUE(
      throws_error([&] { read_cloud(dir / "folder.pcd"); }, {"folder.pcd", "not a regular file"}));
}

}  // namespace
}  // namespace relief::io
