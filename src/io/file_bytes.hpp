#pragma once
// Whole-file reads and writes; errors name the path.
#include <filesystem>
#include <string>
#include <string_view>

namespace relief::io {

std::string read_file_bytes(const std::filesystem::path& path);
void write_file_bytes(const std::filesystem::path& path, std::string_view bytes);

}  // namespace relief::io
