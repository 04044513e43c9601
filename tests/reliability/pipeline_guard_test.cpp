// Issue 15 ("Hostile inputs, second round"), the pipeline's side: misuse from two threads, a
// moved-from pipeline, a pose beyond 1e9 m up or down, clouds over
// input.max_points and an allocation that fails. Each test failed (most of them crashed) before
// its guard.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <utility>

#include "address_sanitizer.hpp"
#include "reliability_support.hpp"

using namespace relief;
using namespace relief::test;

namespace {

const Drive& short_drive() {
  static const Drive drive = simulate_drive("complex", 2, 2);
  return drive;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Item 4: two threads in one Pipeline crashed 6 runs of 6 (CPU) or corrupted the heap (OpenCL).
// Now the second caller gets relief::Error at once and the first finishes its frame.
TEST(PipelineGuards, ASecondThreadInsideOnePipelineIsRefused) {
  const Drive& drive = short_drive();
  Pipeline pipeline(drive.config);
  std::atomic<int> refused{0}, other_errors{0}, frames{0};
  std::string other;
  const auto work = [&] {
    for (int k = 0; k < 200 && refused == 0; ++k) {
      try {
        pipeline.process(view(drive.clouds[0]), drive.poses[0]);  // equal stamps are accepted
        ++frames;
      } catch (const Error& e) {
        if (contains(e.what(), "another thread is inside this pipeline")) {
          ++refused;
        } else {
          other = e.what();
          ++other_errors;
        }
      }
    }
  };
  std::thread a(work), b(work);
  a.join();
  b.join();
  EXPECT_GE(refused.load(), 1) << "the threads never overlapped in " << frames << " frames";
  EXPECT_EQ(other_errors.load(), 0) << other;
  // The pipeline is still sound for its one thread afterwards.
  const FrameResult result = pipeline.process(view(drive.clouds[1]), drive.poses[1]);
  EXPECT_GT(result.counters.points_used, 0);
}

// Item 5: using a moved-from Pipeline dereferenced a null pointer.
TEST(PipelineGuards, AMovedFromPipelineThrowsFromEveryMember) {
  const Drive& drive = short_drive();
  Pipeline from(drive.config);
  Pipeline to(std::move(from));
  const auto moved_from = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return contains(e.what(), "moved from");
    }
    return false;
  };
  EXPECT_TRUE(moved_from([&] { from.process(view(drive.clouds[0]), drive.poses[0]); }));
  EXPECT_TRUE(moved_from([&] { from.detect(drive.poses[0]); }));
  EXPECT_TRUE(moved_from([&] { (void)from.map(); }));
  EXPECT_TRUE(moved_from([&] { (void)from.layers(); }));
  EXPECT_TRUE(moved_from([&] { (void)from.config(); }));
  EXPECT_GT(to.process(view(drive.clouds[0]), drive.poses[0]).counters.points_used, 0);
  from = Pipeline(drive.config);  // assignment brings it back
  EXPECT_GT(from.process(view(drive.clouds[0]), drive.poses[0]).counters.points_used, 0);
}

// Item 2: z = 1e39 (past FLT_MAX) was accepted; the map held ±Inf and the JSON null. Since item
// 11 the map's heights are kept from a height origin, and only poses beyond 1e9 m are refused.
TEST(PipelineGuards, APoseBeyondTheHeightRangeIsRefusedAndLeavesNoTrace) {
  const Drive& drive = short_drive();
  Pipeline pipeline(drive.config);
  pipeline.process(view(drive.clouds[0]), drive.poses[0]);
  const MapRecord before = record_map(pipeline.map());
  for (const double z : {1e39, -1e39, 1e30, 1.0000001e9}) {
    Pose high = drive.poses[1];
    high.T_world_sensor.translation().z() = z;
    try {
      pipeline.process(view(drive.clouds[1]), high);
      ADD_FAILURE() << "z = " << z << " was accepted";
    } catch (const Error& e) {
      EXPECT_TRUE(contains(e.what(), "pose: z = ")) << e.what();
      EXPECT_TRUE(contains(e.what(), "1e+09 m")) << e.what();
    }
    EXPECT_THROW(pipeline.detect(high), Error);
  }
  EXPECT_TRUE(record_map(pipeline.map()) == before);
  // Far up but within range: a fresh map at 5 km, every height finite.
  Pipeline up(drive.config);
  Pose raised = drive.poses[0];
  raised.T_world_sensor.translation().z() += 5000;
  const FrameResult result = up.process(view(drive.clouds[0]), raised);
  EXPECT_GT(result.counters.points_used, 0);
  for (const float h : up.map().layer(Layer::height)) EXPECT_FALSE(std::isinf(h));
  for (const auto& box : result.positives) EXPECT_TRUE(std::isfinite(box.center.z()) && std::isfinite(box.height));
}

// Items 8-9, the library's side: input.max_points holds for clouds that come as views too.
TEST(PipelineGuards, ACloudOverMaxPointsIsRefusedNamingTheKey) {
  const Drive& drive = short_drive();
  Config config = drive.config;
  const std::size_t points = drive.clouds[0].size() / 4;
  config.input.max_points = double(points - 1);
  Pipeline pipeline(config);
  try {
    pipeline.process(view(drive.clouds[0]), drive.poses[0]);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "input.max_points = " + std::to_string(points - 1))) << e.what();
  }
  config.input.max_points = double(points);
  Pipeline exact(config);
  EXPECT_EQ(exact.process(view(drive.clouds[0]), drive.poses[0]).counters.points_in, std::int64_t(points));
}

// Item 6: on the CPU backend a failed allocation said only "std::bad_alloc". In a child process
// whose address space is capped at 1 GiB, a 1.6 GB map must fail with a relief::Error that names
// the map's cells and size.
TEST(PipelineGuards, AnAllocationThatFailsSaysWhatAndHowMuch) {
#ifdef RELIEF_TEST_ASAN
  GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space; RLIMIT_AS cannot be set under it";
#else
  int pipe_fd[2];
  ASSERT_EQ(pipe(pipe_fd), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipe_fd[0]);
    const rlimit limit{rlim_t(1) << 30, rlim_t(1) << 30};
    setrlimit(RLIMIT_AS, &limit);
    std::string message = "no error";
    try {
      Config config;
      config.map.length = 2000;  // 20,000² cells at 0.1 m: 4e8 cells, 8 GB of layers
      config.map.max_cells = 1e9;
      config.ground.tile_size = 1.0;
      Pipeline pipeline(config);
      const std::vector<float> one{1, 0, 0, 0};
      Pose pose;
      pipeline.process(view(one), pose);
    } catch (const Error& e) {
      message = std::string("Error: ") + e.what();
    } catch (const std::exception& e) {
      message = std::string("other: ") + e.what();
    }
    (void)!write(pipe_fd[1], message.data(), message.size());
    _exit(0);
  }
  close(pipe_fd[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = read(pipe_fd[0], buffer, sizeof(buffer))) > 0;) message.append(buffer, std::size_t(n));
  close(pipe_fd[0]);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status)) << "the child died (signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ")";
  EXPECT_TRUE(contains(message, "Error: Pipeline")) << message;
  EXPECT_TRUE(contains(message, "out of memory")) << message;
  EXPECT_TRUE(contains(message, "400000000 cells")) << message;
  EXPECT_TRUE(contains(message, "MiB")) << message;
#endif
}

}  // namespace
