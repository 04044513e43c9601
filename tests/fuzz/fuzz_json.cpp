// libFuzzer target: the `relief detect` JSON writer (issue 15). The input's bytes become a frame
// result (numbers of every kind, NaN and Inf included, and strings of any bytes as the source and
// a warning). Writing it must never throw, must give JSON that parses, and what `relief render`
// reads back from it must be the same obstacles or a relief::Error (a null where a number was).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "cli/json_output.hpp"
#include "cli/render.hpp"
#include "relief/error.hpp"

namespace {
struct Bytes {
  const std::uint8_t* data;
  std::size_t size, at = 0;
  double number() {
    double v = 0;
    if (at + sizeof v <= size) std::memcpy(&v, data + at, sizeof v);
    at += sizeof v;
    return v;
  }
  std::string text() {
    if (at >= size) return {};
    const std::size_t length = data[at];
    ++at;
    const std::size_t n = std::min(length, size - at);
    std::string s(reinterpret_cast<const char*>(data + std::min(at, size)), n);
    at += n;
    return s;
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in{data, size};
  relief::FrameResult r;
  relief::PositiveObstacle box;
  box.center = {in.number(), in.number(), in.number()};
  box.length = in.number();
  box.width = in.number();
  box.height = in.number();
  box.yaw = in.number();
  for (auto& c : box.footprint) c = {in.number(), in.number()};
  box.crossing.reason = in.text();
  r.positives.push_back(box);
  relief::NegativeObstacle hole;
  hole.edge.center = {in.number(), in.number()};
  hole.edge.ends = {Eigen::Vector2d(in.number(), in.number()), Eigen::Vector2d(in.number(), in.number())};
  hole.edge.normal_yaw = in.number();
  hole.edge.width = in.number();
  hole.depth = in.number();
  r.negatives.push_back(hole);
  relief::Trench trench;
  trench.edge = hole.edge;
  trench.span = in.number();
  if (in.number() > 0) trench.depth = in.number();
  r.trenches.push_back(trench);
  r.warnings.push_back(in.text());
  r.timing_ms.total = in.number();  // any number, NaN and infinities included
  r.counters.clusters = std::int64_t(in.number() > 0 ? size : 0);
  const std::string source = in.text();

  const std::string text = relief::cli::json_text({{"frames", nlohmann::json::array({relief::cli::frame_json(0, source, r)})}});
  const auto back = nlohmann::json::parse(text, nullptr, false);
  if (back.is_discarded()) __builtin_trap();
  try {
    const relief::FrameResult read = relief::cli::obstacles_from_json(back, -1, "fuzz.json");
    // Read back means every number was finite and came back bit for bit.
    if (read.positives.size() != 1 || read.positives[0].height != box.height ||
        read.negatives.size() != 1 || read.negatives[0].depth != hole.depth || read.trenches.size() != 1)
      __builtin_trap();
  } catch (const relief::Error&) {
  }
  return 0;
}
