// The same input gives bit-identical maps, detection layers and obstacles through the whole
// Pipeline (cpu backend), whatever the thread count (config key `threads`, or OpenMP's setting
// with threads 0) and whatever the order of the points.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <random>

#include "reliability_support.hpp"

using namespace relief;
using namespace relief::test;

namespace {

// The points of every cloud of `drive` in a random order (4 floats move together).
Drive shuffled(Drive drive, std::uint32_t seed) {
  std::mt19937 rng(seed);
  for (std::vector<float>& cloud : drive.clouds) {
    std::vector<std::array<float, 4>> points(cloud.size() / 4);
    std::memcpy(points.data(), cloud.data(), cloud.size() * sizeof(float));
    std::shuffle(points.begin(), points.end(), rng);
    std::memcpy(cloud.data(), points.data(), cloud.size() * sizeof(float));
  }
  return drive;
}

std::vector<FrameRecord> run_with_threads(Drive drive, int threads) {
  drive.config.threads = threads;
  return run_drive(drive);
}

// threads 0: the count OpenMP gives the calling thread.
std::vector<FrameRecord> run_with_openmp_threads(Drive drive, int threads) {
  const int previous = omp_get_max_threads();
  omp_set_num_threads(threads);
  drive.config.threads = 0;
  std::vector<FrameRecord> records = run_drive(drive);
  omp_set_num_threads(previous);
  return records;
}

void expect_identical(const std::vector<FrameRecord>& a, const std::vector<FrameRecord>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t f = 0; f < a.size(); ++f) {
    EXPECT_TRUE(a[f].map == b[f].map) << what << ": map differs at frame " << f;
    EXPECT_TRUE(a[f].layers == b[f].layers) << what << ": detection layers differ at frame " << f;
    EXPECT_TRUE(a[f].obstacles == b[f].obstacles) << what << ": obstacles differ at frame " << f;
    EXPECT_TRUE(a[f].counters == b[f].counters) << what << ": counters differ at frame " << f;
  }
}

}  // namespace

TEST(Determinism, SameDriveSameBitsAcrossRunsThreadCountsAndPointOrders) {
  const Drive drive = simulate_drive("complex", 5, 12);
  const std::vector<FrameRecord> reference = run_with_threads(drive, 1);
  std::size_t obstacles = 0;
  for (const FrameRecord& r : reference) obstacles += r.obstacles.size();
  ASSERT_GT(obstacles, 0u) << "the drive must detect something for the comparison to mean anything";

  expect_identical(reference, run_with_threads(drive, 1), "second run, 1 thread");
  expect_identical(reference, run_with_threads(drive, 2), "2 threads");
  expect_identical(reference, run_with_threads(drive, 3), "3 threads");
  expect_identical(reference, run_with_openmp_threads(drive, 2), "threads 0, OpenMP at 2 threads");
  expect_identical(reference, run_with_threads(shuffled(drive, 1), 2), "shuffled points, 2 threads");
  expect_identical(reference, run_with_threads(shuffled(drive, 2), 1), "shuffled points, 1 thread");
}

// The key applies to relief's own calls only: the caller's OpenMP setting is the same afterwards.
TEST(Determinism, ThreadsKeyLeavesTheCallersOpenMpSettingAlone) {
  Drive drive = simulate_drive("complex", 5, 2);
  const int previous = omp_get_max_threads();
  omp_set_num_threads(3);
  for (int threads : {0, 1, 2}) {
    drive.config.threads = threads;
    Pipeline pipeline(drive.config);
    EXPECT_EQ(omp_get_max_threads(), 3) << "threads " << threads << ", after the constructor";
    pipeline.process(view(drive.clouds[0]), drive.poses[0]);
    EXPECT_EQ(omp_get_max_threads(), 3) << "threads " << threads << ", after process";
    pipeline.detect(drive.poses[0]);
    EXPECT_EQ(omp_get_max_threads(), 3) << "threads " << threads << ", after detect";
    Mapper mapper(drive.config);
    mapper.integrate(view(drive.clouds[1]), drive.poses[1]);
    EXPECT_EQ(omp_get_max_threads(), 3) << "threads " << threads << ", after Mapper::integrate";
  }
  omp_set_num_threads(previous);
}
