#include <gtest/gtest.h>

#include "io/io_test_support.hpp"
#include "relief/io/sequence_io.hpp"

namespace relief::io {
namespace {

using test::ScratchDir;
using test::throws_error;
using test::write_bytes;

std::vector<std::string> names(const std::vector<std::filesystem::path>& paths) {
  std::vector<std::string> out;
  for (const auto& p : paths) out.push_back(p.filename().string());
  return out;
}

TEST(SequenceClouds, UsesVelodyneFolderWhenPresent) {
  ScratchDir dir;
  std::filesystem::create_directory(dir / "velodyne");
  for (const char* n : {"000002.bin", "000000.bin", "000010.bin", "000001.bin", "notes.txt"})
    write_bytes(dir / "velodyne" / n, "");
  write_bytes(dir / "outside.bin", "");  // ignored: the velodyne folder wins
  EXPECT_EQ(names(list_sequence_clouds(dir.path())),
            (std::vector<std::string>{"000000.bin", "000001.bin", "000002.bin", "000010.bin"}));
}

// Issue 15, item 13: the README promises velodyne/*.pcd and *.ply; they were "no .bin scans".
TEST(SequenceClouds, VelodyneFolderMayHoldPcdAndPly) {
  ScratchDir dir;
  std::filesystem::create_directory(dir / "velodyne");
  for (const char* n : {"000001.ply", "000000.pcd", "000002.pcd", "readme.txt"}) write_bytes(dir / "velodyne" / n, "");
  EXPECT_EQ(names(list_sequence_clouds(dir.path())),
            (std::vector<std::string>{"000000.pcd", "000001.ply", "000002.pcd"}));
  std::filesystem::remove(dir / "velodyne" / "000000.pcd");
  std::filesystem::remove(dir / "velodyne" / "000001.ply");
  std::filesystem::remove(dir / "velodyne" / "000002.pcd");
  EXPECT_TRUE(throws_error([&] { list_sequence_clouds(dir.path()); }, {"velodyne", "no .bin, .pcd or .ply"}));
}

TEST(SequenceClouds, FlatFolderTakesBinPcdAndPlyInNameOrder) {
  ScratchDir dir;
  for (const char* n : {"b.pcd", "a.ply", "c.bin", "poses.txt", "d.las"}) write_bytes(dir / n, "");
  std::filesystem::create_directory(dir / "e.pcd");  // a folder, not a cloud
  EXPECT_EQ(names(list_sequence_clouds(dir.path())),
            (std::vector<std::string>{"a.ply", "b.pcd", "c.bin"}));
}

TEST(SequenceFiles, PairsEachCloudWithItsLineOfPosesTxtAndRefusesAnotherCount) {
  ScratchDir dir;
  for (const char* n : {"000001.bin", "000000.bin"}) write_bytes(dir / n, "");
  Eigen::Isometry3d first = Eigen::Isometry3d::Identity(), second = first;
  second.translation() << 1.5, -2, 0.25;
  write_poses(dir / "poses.txt", {first, second});
  const SequenceFiles files = read_sequence_files(dir.path());
  EXPECT_EQ(names(files.clouds), (std::vector<std::string>{"000000.bin", "000001.bin"}));
  ASSERT_EQ(files.poses.size(), 2u);
  EXPECT_TRUE(files.poses[1].isApprox(second));
  write_poses(dir / "poses.txt", {first, second, second});
  EXPECT_TRUE(throws_error([&] { read_sequence_files(dir.path()); },
                           {"poses.txt", "3 poses for 2 clouds", "one line per cloud"}));
}

TEST(SequenceClouds, ErrorsNameTheDirectory) {
  ScratchDir dir;
  EXPECT_TRUE(
      throws_error([&] { list_sequence_clouds(dir.path()); }, {dir.path().string(), "no .bin"}));
  EXPECT_TRUE(throws_error([&] { list_sequence_clouds(dir / "missing"); },
                           {(dir / "missing").string(), "no such directory"}));
  std::filesystem::create_directory(dir / "velodyne");
  write_bytes(dir / "a.pcd", "");
  EXPECT_TRUE(throws_error([&] { list_sequence_clouds(dir.path()); }, {"velodyne", "no .bin"}));
}

}  // namespace
}  // namespace relief::io
