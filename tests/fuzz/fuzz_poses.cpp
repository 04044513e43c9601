// libFuzzer target: relief::io::parse_poses must return finite rigid poses or throw relief::Error.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"
#include "relief/error.hpp"
#include "relief/io/sequence_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    for (const auto& pose :
         relief::io::parse_poses(relief::io::fuzz::as_string(data, size), "fuzz.txt"))
      if (!pose.matrix().allFinite()) __builtin_trap();
  } catch (const relief::Error&) {
  }
  return 0;
}
