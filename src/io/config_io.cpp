// relief::Config from and to YAML. The YAML nesting is only a spelling of the dotted keys of
// relief::parameter_table(): `ground: {th_dist: 0.05}` is set_parameter("ground.th_dist", "0.05"),
// so this file knows no parameter by name and never falls out of step with config.cpp.
#include "relief/io/config_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/file_bytes.hpp"
#include "io/io_error.hpp"

namespace relief::io {

namespace {

// yaml-cpp marks are 0-based (and -1 when unknown); editors count lines from 1.
std::size_t line_of(const YAML::Mark& mark) {
  return mark.line < 0 ? 1 : static_cast<std::size_t>(mark.line) + 1;
}
std::size_t line_of(const YAML::Node& node) { return line_of(node.Mark()); }

void apply_node(const YAML::Node& node, const std::string& prefix, const std::string& name,
                Config& config) {
  for (const auto& entry : node) {
    const YAML::Node& key = entry.first;
    const YAML::Node& value = entry.second;
    const std::size_t line = line_of(key);
    if (!key.IsScalar()) fail_at_line(name, line, "keys must be plain names");
    const std::string path = prefix.empty() ? key.Scalar() : prefix + "." + key.Scalar();
    if (value.IsMap()) {
      apply_node(value, path, name, config);
    } else if (value.IsScalar()) {
      try {
        set_parameter(config, path, value.Scalar());
      } catch (const Error& e) {
        fail_at_line(name, line_of(value), e.what());
      }
    } else if (value.IsSequence() && is_list_parameter(path) &&
               std::all_of(value.begin(), value.end(), [](const YAML::Node& v) { return v.IsScalar(); })) {
      // A list of numbers (robot.body): the same text as `--set key=a,b,c`.
      std::string text;
      for (const auto& item : value) {
        if (!text.empty()) text += ',';
        text += item.Scalar();
      }
      try {
        set_parameter(config, path, text);
      } catch (const Error& e) {
        fail_at_line(name, line_of(value), e.what());
      }
    } else {
      fail_at_line(
          name, line,
          path + ": expected " + (is_list_parameter(path) ? "a list of numbers" : "a single value") + ", not " +
              (value.IsSequence() ? "a list" : value.IsMap() ? "a map" : "nothing"));
    }
  }
}

// A value as YAML: plain when that reads back as the same text, double-quoted otherwise.
std::string yaml_scalar(const std::string& value) {
  bool plain = !value.empty();
  for (const char c : value)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ||
                      c == '+' || c == '_');
  if (plain) return value;
  // Double-quoted YAML: escape the quote, the backslash and control bytes (a raw newline would
  // be folded into a space when read back).
  std::string out = "\"";
  for (const char c : value) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

void apply_config_yaml(const std::string& text, const std::string& name, Config& config) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail_at_line(name, line_of(e.mark), e.msg);
  }
  if (root.IsNull()) return;  // an empty file changes nothing
  if (!root.IsMap()) fail_at_line(name, line_of(root), "expected a map of parameters at the top");
  try {
    apply_node(root, "", name, config);
  } catch (const YAML::Exception& e) {  // e.g. an alias to a missing anchor
    fail_at_line(name, line_of(e.mark), e.msg);
  }
}

void load_config(const std::filesystem::path& path, Config& config) {
  apply_config_yaml(read_file_bytes(path), path.string(), config);
}

std::string dump_config_yaml(const Config& config) {
  // Group by the first key component, in the order parameter_table() first names each group.
  std::vector<std::pair<std::string, std::vector<ParameterInfo>>> groups;
  for (auto& p : parameter_table()) {
    const auto dot = p.key.find('.');
    const std::string group = dot == std::string::npos ? std::string() : p.key.substr(0, dot);
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == group; });
    if (it == groups.end()) it = groups.insert(groups.end(), {group, {}});
    it->second.push_back(std::move(p));
  }
  auto line = [&config](const ParameterInfo& p, std::size_t skip, const char* indent) {
    std::string description = p.description;
    for (char& c : description)
      if (c == '\n') c = ' ';
    return indent + p.key.substr(skip) + ": " + yaml_scalar(get_parameter(config, p.key)) + "  # " +
           description + " (default " + p.default_value + ")\n";
  };
  std::string out = "# relief configuration: every parameter, its value and its meaning.\n";
  for (const auto& [group, parameters] : groups) {
    out += "\n";
    if (group.empty()) {
      for (const auto& p : parameters) out += line(p, 0, "");
    } else {
      out += group + ":\n";
      for (const auto& p : parameters) out += line(p, group.size() + 1, "  ");
    }
  }
  return out;
}

}  // namespace relief::io
