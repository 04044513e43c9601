#include "io/file_bytes.hpp"

#include <fstream>
#include <system_error>

#include "io/io_error.hpp"

namespace relief::io {

std::string read_file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    fail(path.string(), std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) fail(path.string(), "cannot open for reading");
  const std::streamoff size = file.tellg();
  if (size < 0) fail(path.string(), "cannot tell the file size");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  file.seekg(0);
  if (!file.read(bytes.data(), size)) fail(path.string(), "read error");
  return bytes;
}

void write_file_bytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) fail(path.string(), "cannot open for writing");
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.close();
  if (!file) fail(path.string(), "write error");
}

}  // namespace relief::io
