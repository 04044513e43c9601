#pragma once
// Line-by-line reading and number parsing for the text parts of files (PCD and PLY headers and
// ascii bodies, poses.txt). Numbers go through std::from_chars / std::to_chars, which ignore the
// C locale (a German locale must not turn "0.5" into an error) and round-trip exactly.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace relief::io {

class LineReader {
 public:
  // `offset` skips that many bytes of `text` first.
  explicit LineReader(std::string_view text, std::size_t offset = 0) : text_(text), pos_(offset) {}

  // The next line without its "\n" or "\r\n"; false at the end of the text.
  bool next(std::string_view& line);
  // 1-based number of the line that next() returned last.
  std::size_t line_number() const { return line_; }
  // Byte offset just past the line that next() returned last (where a binary body starts).
  std::size_t offset() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_;
  std::size_t line_ = 0;
};

// Splits on spaces and tabs into `tokens` (cleared first, reused to avoid allocations per line).
void split_tokens(std::string_view line, std::vector<std::string_view>& tokens);

// Whole-token parses; false for anything else (empty, trailing characters, out of range).
// parse_double accepts "nan" and "inf" as well as an optional leading '+'.
bool parse_double(std::string_view token, double& value);
bool parse_unsigned(std::string_view token, std::uint64_t& value);
// Parses straight to float, so that a float written by format_number reads back bit for bit
// (going through double could round twice). Magnitudes beyond float's range become ±inf, tiny
// ones 0 or a denormal, as a double would after conversion.
bool parse_float(std::string_view token, float& value);

// Shortest text that reads back as exactly the same value ("nan", "inf" for non-finite ones).
std::string format_number(float value);
std::string format_number(double value);

}  // namespace relief::io
