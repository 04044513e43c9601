#include "io/cloud_fields.hpp"

#include <algorithm>
#include <unordered_set>

#include "io/io_error.hpp"

namespace relief::io {

std::vector<int> order_channels(const std::vector<std::string>& names,
                                std::vector<std::string>& fields, const std::string& where) {
  fields = {"x", "y", "z"};
  std::vector<int> channel(names.size(), -1);
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    if (n.empty()) continue;
    if (!seen.insert(n).second) fail(where, "field " + quote_token(n) + " appears twice");
    if (n == "x" || n == "y" || n == "z") {
      channel[i] = n[0] - 'x';
    } else {
      channel[i] = static_cast<int>(fields.size());
      fields.push_back(n);
    }
  }
  for (const char* axis : {"x", "y", "z"})
    if (!seen.count(axis)) fail(where, std::string("no ") + axis + " field");
  return channel;
}

void check_point_count(std::size_t points, const ReadLimits& limits, const std::string& where) {
  if (points > limits.max_points)
    fail(where, std::to_string(points) + " points is more than input.max_points = " +
                    std::to_string(limits.max_points) +
                    " (the points-per-cloud cap; raise it with --max-points or input.max_points)");
}

void check_writable(const Cloud& cloud, const std::string& path) {
  const auto& f = cloud.fields;
  if (f.size() < 3 || f[0] != "x" || f[1] != "y" || f[2] != "z")
    fail(path, "cannot write a cloud whose fields do not start with x y z");
  for (const auto& name : f) {
    const bool bad =
        name.empty() || std::any_of(name.begin(), name.end(), [](char c) {
          return static_cast<unsigned char>(c) <= ' ' || static_cast<unsigned char>(c) >= 0x7f;
        });
    if (bad)
      fail(path, "cannot write field name " + quote_token(name) + " (must be one printable token)");
  }
  if (cloud.data.size() % f.size() != 0)
    fail(path, "cloud has " + std::to_string(cloud.data.size()) +
                   " floats, not a multiple of its " + std::to_string(f.size()) + " fields");
}

}  // namespace relief::io
