#pragma once
// LZF (Marc Lehmann's liblzf format), the compression of PCD "binary_compressed" files.
//
// A stream is a sequence of chunks, each starting with a control byte c:
//   c < 32:  a literal run; the next c + 1 bytes are copied to the output.
//   c >= 32: a back reference; length L = c >> 5 (if L == 7, add the next byte), then the
//            distance D = ((c & 31) << 8) + next byte; copy L + 2 bytes starting D + 1 bytes
//            back in the output (the copy may overlap what it writes).
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace relief::io {

// The largest output that `compressed_size` bytes of LZF can decode to: a 3-byte back reference
// yields at most 264 bytes, so nothing expands by more than 88x. Lets a reader reject a declared
// uncompressed size before allocating it.
inline constexpr std::size_t lzf_max_expansion = 88;

// Decodes `in` into exactly `output_size` bytes. Returns nullopt for a corrupt stream: a chunk
// that runs past the input, a reference before the output's start, output longer or shorter
// than `output_size`.
std::optional<std::string> lzf_decompress(std::string_view in, std::size_t output_size);

// Encodes `in` (never fails; incompressible data grows by one byte per 32).
std::string lzf_compress(std::string_view in);

}  // namespace relief::io
