#pragma once
// The one place that formats relief::io error messages, so every reader names the file and the
// position the same way: "<file>:<line>: ..." for text, "<file>: byte <offset>: ..." for binary.
#include <cstddef>
#include <string>
#include <string_view>

#include "relief/error.hpp"

namespace relief::io {

[[noreturn]] inline void fail(const std::string& name, const std::string& message) {
  throw Error(name + ": " + message);
}

[[noreturn]] inline void fail_at_line(const std::string& name, std::size_t line,
                                      const std::string& message) {
  throw Error(name + ":" + std::to_string(line) + ": " + message);
}

[[noreturn]] inline void fail_at_byte(const std::string& name, std::size_t offset,
                                      const std::string& message) {
  throw Error(name + ": byte " + std::to_string(offset) + ": " + message);
}

// A token from an untrusted file, quoted and shortened for an error message; control bytes
// become '?' so that binary garbage cannot garble the terminal.
inline std::string quote_token(std::string_view token) {
  constexpr std::size_t max_length = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < token.size() && i < max_length; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (token.size() > max_length) out += "...";
  return out + "'";
}

}  // namespace relief::io
