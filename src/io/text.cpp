#include "io/text.hpp"

#include <charconv>
#include <system_error>

#include "io/scalar.hpp"

namespace relief::io {

bool LineReader::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  const std::size_t end = text_.find('\n', pos_);
  const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
  line = text_.substr(pos_, stop - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end == std::string_view::npos ? text_.size() : end + 1;
  ++line_;
  return true;
}

void split_tokens(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

namespace {
// from_chars for floating types, with the leading '+' that C's strtod and many writers accept.
template <typename T>
std::errc parse_real(std::string_view token, T& value) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
  if (token.empty()) return std::errc::invalid_argument;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec == std::errc() && ptr != end) return std::errc::invalid_argument;
  return ec;
}
}  // namespace

bool parse_double(std::string_view token, double& value) {
  return parse_real(token, value) == std::errc();
}

bool parse_float(std::string_view token, float& value) {
  const std::errc ec = parse_real(token, value);
  if (ec != std::errc::result_out_of_range) return ec == std::errc();
  double wide = 0.0;
  if (!parse_double(token, wide)) return false;
  value = to_float(wide);
  return true;
}

bool parse_unsigned(std::string_view token, std::uint64_t& value) {
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end && !token.empty();
}

namespace {
template <typename T>
std::string format(T value) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return ec == std::errc() ? std::string(buffer, ptr) : std::string("nan");
}
}  // namespace

std::string format_number(float value) { return format(value); }
std::string format_number(double value) { return format(value); }

}  // namespace relief::io
