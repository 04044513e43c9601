// The same input gives bit-identical maps, detection layers and obstacles through the whole
// Pipeline (cpu backend), whatever the OpenMP thread count and whatever the order of the points.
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

std::vector<FrameRecord> run_with_threads(const Drive& drive, int threads) {
  const int previous = omp_get_max_threads();
  omp_set_num_threads(threads);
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
  expect_identical(reference, run_with_threads(shuffled(drive, 1), 2), "shuffled points, 2 threads");
  expect_identical(reference, run_with_threads(shuffled(drive, 2), 1), "shuffled points, 1 thread");
}
