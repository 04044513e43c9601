// Issue 14, "Faults": with the address space capped, a large map on the OpenCL backend died on
// PoCL's assertion (SIGABRT: PoCL allocates a buffer on first use, and aborts when that fails)
// instead of throwing a relief::Error.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "address_sanitizer.hpp"
#include "relief/relief.hpp"

namespace relief {
namespace {

// In a process whose address space is capped at 1 GiB, a 400 m map (16 million cells: about
// 1.1 GiB of layers on the device and as much again on the host) must fail with a relief::Error
// that says it ran out of memory, and the process must go on. The death test runs in a fresh
// process ("threadsafe" style: the test binary again), so no PoCL state of earlier tests is
// forked.
TEST(OpenClFaults, AnAllocationThatFailsIsAnErrorAndNotAnAbort) {
#ifdef RELIEF_TEST_ASAN
  GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space; RLIMIT_AS cannot be set under it";
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto capped_run = [] {
    Config config;
    config.backend = "opencl";
    config.map.length = 400;
    config.map.max_cells = 1e9;
    // The programs for this map size are built first, without the cap: PoCL compiling under it
    // runs out of memory inside LLVM and then hangs on a lock of its own (PoCL 3.1), which no
    // caller can turn into an error. Built once, they are the process's (SharedDevice), and what
    // the capped pipeline below allocates is its buffers only.
    { const Pipeline uncapped(config); }
    const rlimit limit{rlim_t(1) << 30, rlim_t(1) << 30};
    setrlimit(RLIMIT_AS, &limit);
    std::string message = "no error";
    try {
      Pipeline pipeline(config);
      const std::vector<float> one{1, 0, -0.8f, 0};
      Pose pose;
      pipeline.process(PointCloudView(one.data(), 1, 4 * sizeof(float)), pose);
    } catch (const Error& e) {
      message = std::string("Error: ") + e.what();
    } catch (const std::exception& e) {
      message = std::string("other: ") + e.what();
    }
    std::fprintf(stderr, "%s\n", message.c_str());
    std::exit(0);
  };
  // Either the device's buffers (CL_OUT_OF_HOST_MEMORY from clCreateBuffer) or the host's mirror
  // of the map (std::bad_alloc, which Pipeline names) is the allocation that fails first.
  EXPECT_EXIT(capped_run(), testing::ExitedWithCode(0),
              "Error: (OpenCL: allocating a buffer of [0-9]+ bytes on .* failed: CL_(OUT_OF_HOST_MEMORY|"
              "MEM_OBJECT_ALLOCATION_FAILURE|OUT_OF_RESOURCES)|Pipeline: out of memory for a map of 16000000 cells)");
#endif
}

}  // namespace
}  // namespace relief
