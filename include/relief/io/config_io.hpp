#pragma once
// relief::Config from YAML: nested maps whose dotted paths are the keys of parameter_table()
// (e.g. `ground: {th_dist: 0.05}`).
#include <filesystem>
#include <string>

#include "relief/config.hpp"

namespace relief::io {

// Applies every key of the YAML file to `config`. Throws relief::Error naming the file and the
// key for unknown keys, values that do not parse, out-of-range values, or YAML syntax errors
// (with line).
void load_config(const std::filesystem::path& path, Config& config);
void apply_config_yaml(const std::string& text, const std::string& name, Config& config);
// Writes every parameter with its value and meaning as commented YAML.
std::string dump_config_yaml(const Config& config);

}  // namespace relief::io
