// libFuzzer target: relief::io::apply_config_yaml must apply the YAML or throw relief::Error; no
// yaml-cpp or standard exception may escape. A config that was accepted must dump and reload.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"
#include "relief/config.hpp"
#include "relief/error.hpp"
#include "relief/io/config_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  relief::Config config;
  try {
    relief::io::apply_config_yaml(relief::io::fuzz::as_string(data, size), "fuzz.yaml", config);
  } catch (const relief::Error&) {
    return 0;
  }
  relief::Config again;
  relief::io::apply_config_yaml(relief::io::dump_config_yaml(config), "dump.yaml", again);
  if (relief::io::dump_config_yaml(again) != relief::io::dump_config_yaml(config)) __builtin_trap();
  return 0;
}
