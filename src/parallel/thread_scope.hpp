#pragma once
// The OpenMP thread count of relief's parallel regions for the length of one call (config key
// `threads`, docs/configuration.md). OpenMP keeps the count per calling thread, so this sets it
// on entry and puts the caller's own setting back on exit: an application's other OpenMP code,
// and other Pipelines on other threads, are not touched.
#include <omp.h>

namespace relief {

class ThreadScope {
 public:
  // threads 0: leave the caller's OpenMP setting (OMP_NUM_THREADS, else one thread per core).
  explicit ThreadScope(int threads) : previous_(omp_get_max_threads()), set_(threads > 0) {
    if (set_) omp_set_num_threads(threads);
  }
  ~ThreadScope() {
    if (set_) omp_set_num_threads(previous_);
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_;
  bool set_;
};

}  // namespace relief
