// libFuzzer target: relief::io::parse_pcd must turn any input into a valid Cloud or a
// relief::Error.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"
#include "relief/error.hpp"
#include "relief/io/cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    relief::io::fuzz::check_cloud(
        relief::io::parse_pcd(relief::io::fuzz::as_string(data, size), "fuzz.pcd"));
  } catch (const relief::Error&) {
  }
  return 0;
}
