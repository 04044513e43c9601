// libFuzzer target: `relief render` (issue 15). The input is a map PCD, optionally followed by a
// line "#json" and a detections JSON. Reading, laying out and drawing must end in a PNG or a
// relief::Error; a crash or a hang (libFuzzer's -timeout) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "cli/render.hpp"
#include "fuzz_check.hpp"
#include "relief/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = relief::io::fuzz::as_string(data, size);
  const std::size_t split = bytes.find("\n#json\n");
  const std::string pcd = bytes.substr(0, split);
  try {
    relief::io::ReadLimits limits;
    limits.max_points = 100000;  // the cap's own path; keeps each run within the fuzzer's memory
    // The resolution comes from the input too, so that tiny and huge ones are tried.
    const double resolution = pcd.empty() ? 0.1 : 0.001 * double(1 + (unsigned char)(pcd.back()) * 4);
    relief::cli::RenderInput input =
        relief::cli::map_from_cloud(relief::io::parse_pcd(pcd, "fuzz.pcd", limits), resolution, "fuzz.pcd");
    if (split != std::string::npos) {
      const auto json = nlohmann::json::parse(bytes.substr(split + 7), nullptr, false);
      if (!json.is_discarded()) input.obstacles = relief::cli::obstacles_from_json(json, -1, "fuzz.json");
    }
    // Drawing costs what the picture's pixels do (an 8192-cell side takes seconds under ASan);
    // bigger maps take the same code paths, so the fuzzer draws small ones and stays fast.
    if (input.grid.size > 128) return 0;
    const std::string png = relief::cli::encode_png(input);
    if (png.size() < 8 || png.compare(1, 3, "PNG") != 0) __builtin_trap();
  } catch (const relief::Error&) {
  }
  return 0;
}
