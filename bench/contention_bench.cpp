// The whole frame on shared cores, and the first frame of a new Pipeline.
//
// A robot's computer runs other nodes on the cores relief runs on. `loaded` starts one competing
// thread per core that spins without pause (at relief's own priority) for as long as the frames
// run; `quiet` runs the same frames without it. Each iteration is one Pipeline::process of the
// OS1-64 drive, either `back_to_back` (as `relief detect` runs a recorded sequence: relief never
// sleeps, so the scheduler gives it a fair share of the cores and no more) or `10hz` (each frame
// starts 100 ms after the last, as a lidar delivers them: relief sleeps between frames, and the
// scheduler lets a task that slept run first when it wakes).
// Names:
//   contention/frame/cpu/os1-64/<quiet|loaded>/<back_to_back|10hz>/threads:<default|0|1|2>
//   first_frame/cpu/os1-64/threads:<default|0|1|2>
//   new_pipeline/<backend>/map:<metres>/threads:1
// (threads:0 is OpenMP's own choice, one thread per core: relief's behaviour before the
// `threads` key.)
// Counters: median_ms, p90_ms and max_ms of the frames; first_frame additionally first_ms (the
// first Pipeline::process of a freshly constructed Pipeline), steady_ms (the median of the frames
// after the warm-up drive) and first_over_steady. new_pipeline: each iteration constructs a
// Pipeline and runs its first frame (the OS1-64 drive's first scan), and keeps it, as a process
// with many robots' or many sensors' pipelines does; counter resident_mb_per_pipeline (the
// growth of the process's resident memory over the iterations, per pipeline).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <memory>
#include <thread>

#include <omp.h>
#include <unistd.h>

#include "bench_inputs.hpp"
#include "relief/pipeline.hpp"

namespace relief::bench {

namespace {

using Clock = std::chrono::steady_clock;

// One spinning thread per core until destroyed.
class BusyCores {
 public:
  BusyCores() {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned c = 0; c < cores; ++c)
      threads_.emplace_back([this] {
        double x = 1;
        while (!stop_.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
        sink_ += x > 0;
      });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // every spinner is running
  }
  ~BusyCores() {
    stop_ = true;
    for (std::thread& t : threads_) t.join();
  }
  BusyCores(const BusyCores&) = delete;
  BusyCores& operator=(const BusyCores&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::atomic<int> sink_{0};
  std::vector<std::thread> threads_;
};

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// The q-quantile (0..1) of `ms`, nearest rank.
double quantile(std::vector<double> ms, double q) {
  if (ms.empty()) return 0;
  const std::size_t k = std::min(ms.size() - 1, std::size_t(q * double(ms.size())));
  std::nth_element(ms.begin(), ms.begin() + std::ptrdiff_t(k), ms.end());
  return ms[k];
}

void report(benchmark::State& state, const std::vector<double>& ms) {
  state.counters["median_ms"] = quantile(ms, 0.5);
  state.counters["p90_ms"] = quantile(ms, 0.9);
  state.counters["max_ms"] = ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
}

// threads -1: the key's default (Config::threads); 0: OpenMP's own choice, one thread per core.
Config contention_config(int threads) {
  Config config = make_config("os1-64", "cpu");
  config.threads = threads < 0 ? Config().threads : threads;
  if (threads == 0) use_threads(omp_get_num_procs());  // undo what other benchmarks set
  return config;
}

void run_contention(benchmark::State& state, int threads, bool loaded, bool paced) {
  const Drive& d = drive("os1-64");
  Pipeline pipeline(contention_config(threads));
  std::size_t k = 0;
  for (; k < std::size_t(kDriveFrames); ++k) pipeline.process(d.scans[ping_pong(k)].view(), pose_at(d, k));
  std::vector<double> ms;
  {
    std::unique_ptr<BusyCores> busy = loaded ? std::make_unique<BusyCores>() : nullptr;
    auto next = Clock::now();
    for (auto _ : state) {
      if (paced) std::this_thread::sleep_until(next);
      const auto t = Clock::now();
      next = std::max(next + std::chrono::milliseconds(100), t);
      pipeline.process(d.scans[ping_pong(k)].view(), pose_at(d, k));
      ms.push_back(ms_since(t));
      ++k;
    }
  }
  report(state, ms);
}

void run_first_frame(benchmark::State& state, int threads) {
  const Drive& d = drive("os1-64");
  const Config config = contention_config(threads);
  std::vector<double> first, steady;
  for (auto _ : state) {
    Pipeline pipeline(config);
    auto t = Clock::now();
    pipeline.process(d.scans[0].view(), pose_at(d, 0));
    first.push_back(ms_since(t));
    for (std::size_t k = 1; k < 2 * std::size_t(kDriveFrames); ++k) {
      t = Clock::now();
      pipeline.process(d.scans[ping_pong(k)].view(), pose_at(d, k));
      if (k >= std::size_t(kDriveFrames)) steady.push_back(ms_since(t));
    }
  }
  state.counters["first_ms"] = quantile(first, 0.5);
  state.counters["steady_ms"] = quantile(steady, 0.5);
  state.counters["first_over_steady"] = quantile(first, 0.5) / std::max(1e-9, quantile(steady, 0.5));
}

// The process's resident memory (Linux: /proc/self/statm), MiB.
double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  double size = 0, resident = 0;
  statm >> size >> resident;
  return resident * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

void run_new_pipeline(benchmark::State& state, const std::string& backend, double map_length) {
  const Drive& d = drive("os1-64");
  Config config = make_config("os1-64", backend, map_length);
  config.threads = 1;
  std::vector<std::unique_ptr<Pipeline>> kept;
  const double before = resident_mb();
  for (auto _ : state) {
    try {
      kept.push_back(std::make_unique<Pipeline>(config));
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return;
    }
    kept.back()->process(d.scans[0].view(), pose_at(d, 0));
  }
  const double pipelines = double(std::max<std::size_t>(1, kept.size()));
  state.counters["resident_mb_per_pipeline"] = (resident_mb() - before) / pipelines;
}

std::string threads_name(int threads) { return threads < 0 ? "default" : std::to_string(threads); }

const bool registered = [] {
  for (int threads : {-1, 0, 1, 2}) {
    for (bool paced : {false, true})
      for (bool loaded : {false, true})
        benchmark::RegisterBenchmark(("contention/frame/cpu/os1-64/" + std::string(loaded ? "loaded" : "quiet") +
                                      (paced ? "/10hz" : "/back_to_back") + "/threads:" + threads_name(threads))
                                         .c_str(),
                                     [=](benchmark::State& state) { run_contention(state, threads, loaded, paced); })
            ->UseRealTime()
            ->Iterations(paced ? 50 : 200)
            ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("first_frame/cpu/os1-64/threads:" + threads_name(threads)).c_str(),
                                 [=](benchmark::State& state) { run_first_frame(state, threads); })
        ->UseRealTime()
        ->Iterations(10)
        ->Unit(benchmark::kMillisecond);
  }
  for (const std::string backend : {"cpu", "opencl"})
    for (int length : {10, 20})
      benchmark::RegisterBenchmark(
          ("new_pipeline/" + backend + "/map:" + std::to_string(length) + "/threads:1").c_str(),
          [=](benchmark::State& state) { run_new_pipeline(state, backend, length); })
          ->UseRealTime()
          ->Iterations(100)
          ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace

}  // namespace relief::bench
