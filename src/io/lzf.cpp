#include "io/lzf.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace relief::io {

std::optional<std::string> lzf_decompress(std::string_view in, std::size_t output_size) {
  std::string out(output_size, '\0');
  std::size_t ip = 0;
  std::size_t op = 0;
  while (ip < in.size()) {
    const std::size_t control = static_cast<unsigned char>(in[ip++]);
    if (control < 32) {
      const std::size_t length = control + 1;
      if (length > in.size() - ip || length > output_size - op) return std::nullopt;
      std::memcpy(out.data() + op, in.data() + ip, length);
      ip += length;
      op += length;
      continue;
    }
    std::size_t length = control >> 5;
    if (length == 7) {
      if (ip >= in.size()) return std::nullopt;
      length += static_cast<unsigned char>(in[ip++]);
    }
    if (ip >= in.size()) return std::nullopt;
    const std::size_t distance = ((control & 31) << 8) + static_cast<unsigned char>(in[ip++]) + 1;
    length += 2;
    if (distance > op || length > output_size - op) return std::nullopt;
    // Byte by byte on purpose: a reference may overlap the bytes it produces (run-length).
    for (std::size_t i = 0; i < length; ++i, ++op) out[op] = out[op - distance];
  }
  if (op != output_size) return std::nullopt;
  return out;
}

std::string lzf_compress(std::string_view in) {
  constexpr std::size_t max_literal = 32;
  constexpr std::size_t max_distance = 8192;
  constexpr std::size_t max_length = 264;
  constexpr int hash_bits = 14;

  std::string out;
  out.reserve(in.size() + in.size() / max_literal + 1);
  std::size_t literal_start = 0;  // first byte of the pending literal run
  auto flush_literals = [&](std::size_t end) {
    while (literal_start < end) {
      const std::size_t n = std::min(max_literal, end - literal_start);
      out += static_cast<char>(n - 1);
      out.append(in.data() + literal_start, n);
      literal_start += n;
    }
  };
  auto byte = [&in](std::size_t i) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(in[i]));
  };

  // Last position + 1 of each hashed 3-byte prefix (0 = none yet).
  std::vector<std::size_t> last(std::size_t{1} << hash_bits, 0);
  std::size_t ip = 0;
  while (ip + 2 < in.size()) {
    const std::uint32_t key = (byte(ip) << 16) | (byte(ip + 1) << 8) | byte(ip + 2);
    const std::size_t slot = (key * 2654435761u) >> (32 - hash_bits);
    const std::size_t candidate = last[slot];
    last[slot] = ip + 1;
    if (candidate != 0) {
      const std::size_t ref = candidate - 1;
      const std::size_t distance = ip - ref;
      if (distance <= max_distance && std::memcmp(in.data() + ref, in.data() + ip, 3) == 0) {
        const std::size_t limit = std::min(max_length, in.size() - ip);
        std::size_t length = 3;
        while (length < limit && in[ref + length] == in[ip + length]) ++length;
        flush_literals(ip);
        const std::size_t code = length - 2;
        const std::size_t d = distance - 1;
        if (code < 7) {
          out += static_cast<char>((code << 5) | (d >> 8));
        } else {
          out += static_cast<char>((7 << 5) | (d >> 8));
          out += static_cast<char>(code - 7);
        }
        out += static_cast<char>(d & 0xff);
        ip += length;
        literal_start = ip;
        continue;
      }
    }
    ++ip;
  }
  flush_literals(in.size());
  return out;
}

}  // namespace relief::io
