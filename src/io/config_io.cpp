// relief::Config from and to YAML. The YAML nesting is only a spelling of the dotted keys of
// relief::parameter_table(): `ground: {th_dist: 0.05}` is set_parameter("ground.th_dist", "0.05"),
// so this file knows no parameter by name and never falls out of step with config.cpp.
#include "relief/io/config_io.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>
#include <optional>
#include <sstream>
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

// Dotted key -> the line that set it: a key given twice (`a: 1` and `a: 2`, or `ground:
// {th_dist: ..}` beside `ground.th_dist: ..`) is refused rather than letting the last one win.
using SeenKeys = std::map<std::string, std::size_t>;

void apply_node(const YAML::Node& node, const std::string& prefix, const std::string& name,
                Config& config, SeenKeys& seen) {
  for (const auto& entry : node) {
    const YAML::Node& key = entry.first;
    const YAML::Node& value = entry.second;
    const std::size_t line = line_of(key);
    if (!key.IsScalar()) fail_at_line(name, line, "keys must be plain names");
    const std::string path = prefix.empty() ? key.Scalar() : prefix + "." + key.Scalar();
    if (!value.IsMap()) {
      const auto [first, inserted] = seen.emplace(path, line);
      if (!inserted)
        fail_at_line(name, line, "key '" + path + "' is set twice (first on line " +
                                     std::to_string(first->second) + ")");
    }
    if (value.IsMap()) {
      apply_node(value, path, name, config, seen);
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

// yaml-cpp parses flow collections ([ { ) by recursion, one stack frame per level: a file of
// brackets nested a hundred thousand deep overflows the stack. No configuration nests more than
// a few levels, so deeper flow nesting is refused before the parser sees it.
constexpr int kMaxFlowDepth = 64;

void check_flow_depth(const std::string& text, const std::string& name) {
  int depth = 0;
  std::size_t line = 1;
  char quote = 0;
  bool comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {  // quotes are closed per line: a plain `it's` must not hide the rest
      ++line;
      comment = false;
      quote = 0;
      continue;
    }
    if (comment) continue;
    if (quote) {
      // An escape in a double-quoted scalar (dump_config_yaml writes `\"`) does not end it; the
      // next line's break is still counted.
      if (quote == '"' && c == '\\') {
        if (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '#' && (i == 0 || std::isspace(static_cast<unsigned char>(text[i - 1])))) comment = true;
    if (c == '"' || c == '\'') quote = c;
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') depth = std::max(0, depth - 1);
    if (depth > kMaxFlowDepth)
      fail_at_line(name, line, "brackets nested deeper than " + std::to_string(kMaxFlowDepth) + " levels");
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

// Where a second document of `text` starts, if it has one. Not YAML::LoadAll: yaml-cpp 0.7 (Debian
// 12) loops in it on some malformed input (a lone ",") pushing null documents until memory runs
// out (found by fuzz_config; fixed upstream in yaml-cpp PR #1319). The parser is asked for two
// documents at most.
std::optional<YAML::Mark> second_document(const std::string& text) {
  struct DocumentStarts : YAML::EventHandler {
    std::optional<YAML::Mark> start;
    void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  };
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts handler;
  if (!parser.HandleNextDocument(handler)) return std::nullopt;
  handler.start.reset();
  if (!parser.HandleNextDocument(handler)) return std::nullopt;
  return handler.start ? handler.start : std::optional<YAML::Mark>(YAML::Mark());
}

}  // namespace

void apply_config_yaml(const std::string& text, const std::string& name, Config& config) {
  check_flow_depth(text, name);
  YAML::Node root;
  std::optional<YAML::Mark> second;
  try {
    root = YAML::Load(text);
    second = second_document(text);
  } catch (const YAML::Exception& e) {
    fail_at_line(name, line_of(e.mark), e.msg);
  }
  // A second document would be read by nothing: refuse it rather than drop it unseen.
  if (second) fail_at_line(name, line_of(*second), "a second YAML document; a configuration file holds one");
  if (root.IsNull()) return;
  if (!root.IsMap()) fail_at_line(name, line_of(root), "expected a map of parameters at the top");
  try {
    SeenKeys seen;
    apply_node(root, "", name, config, seen);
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
