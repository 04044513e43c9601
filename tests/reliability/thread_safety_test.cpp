// relief's threading contract (docs/reliability.md): Pipelines share no state but the OpenCL
// device's context and programs, which are thread-safe, so one Pipeline per thread runs
// concurrently with others; const access to one ElevationMap from many threads is safe while
// nothing writes to it.
#include <gtest/gtest.h>

#include <thread>

#include "reliability_support.hpp"

using namespace relief;
using namespace relief::test;

class ThreadSafetyOnBackend : public testing::TestWithParam<const char*> {};

// On OpenCL the threads' pipelines share one device (opencl::shared_device): the first of them
// builds the programs while the others wait for them.
TEST_P(ThreadSafetyOnBackend, OnePipelinePerThreadGivesTheSerialResults) {
  // Different scenes per thread, and two threads on the same one.
  std::vector<Drive> drives = {simulate_drive("complex", 1, 8), simulate_drive("trench", 2, 8),
                               simulate_drive("inclined", 3, 8), simulate_drive("complex", 1, 8)};
  for (Drive& d : drives) d.config.backend = GetParam();
  try {
    Pipeline probe(drives[0].config);
  } catch (const Error& e) {
    GTEST_SKIP() << "no " << GetParam() << " backend here: " << e.what();
  }
  std::vector<std::vector<FrameRecord>> serial;
  for (const Drive& d : drives) serial.push_back(run_drive(d));

  std::vector<std::vector<FrameRecord>> concurrent(drives.size());
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < drives.size(); ++k)
    threads.emplace_back([&, k] { concurrent[k] = run_drive(drives[k]); });
  for (std::thread& t : threads) t.join();

  for (std::size_t k = 0; k < drives.size(); ++k) {
    ASSERT_EQ(concurrent[k].size(), serial[k].size());
    for (std::size_t f = 0; f < serial[k].size(); ++f)
      EXPECT_TRUE(concurrent[k][f] == serial[k][f]) << "pipeline " << k << " frame " << f;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, ThreadSafetyOnBackend, testing::Values("cpu", "opencl"),
                         [](const testing::TestParamInfo<const char*>& info) { return std::string(info.param); });

TEST(ThreadSafety, ConcurrentConstAccessToOneMapIsSafe) {
  const Drive drive = simulate_drive("complex", 4, 3);
  Pipeline pipeline(drive.config);
  for (std::size_t f = 0; f < drive.poses.size(); ++f) pipeline.process(view(drive.clouds[f]), drive.poses[f]);
  const ElevationMap& map = pipeline.map();

  // Everything a reader may call, summed into one record per thread.
  const auto read_all = [&map] {
    std::vector<double> out;
    for (int repeat = 0; repeat < 20; ++repeat) {
      const MapRecord r = record_map(map);
      out.push_back(double(r.bits.size()));
      out.push_back(double(map.known_cells()));
      double sum = 0;
      for (int iy = 0; iy < map.size(); ++iy)
        for (int ix = 0; ix < map.size(); ++ix)
          if (map.is_known(ix, iy)) {
            const auto cell = map.index_of(map.position_of(ix, iy));
            sum += map.at(Layer::height, cell->x(), cell->y()) + map.at(Layer::variance, ix, iy);
          }
      out.push_back(sum);
    }
    return out;
  };
  const std::vector<double> expected = read_all();
  std::vector<std::vector<double>> seen(4);
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < seen.size(); ++k) threads.emplace_back([&, k] { seen[k] = read_all(); });
  for (std::thread& t : threads) t.join();
  for (const auto& s : seen) EXPECT_EQ(s, expected);
}
