// PLY (http://paulbourke.net/dataformats/ply/): ascii, binary_little_endian and
// binary_big_endian. The "vertex" element becomes the cloud, each scalar property a channel;
// every other element (faces, edges, ...) is parsed only to be skipped.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/byte_reader.hpp"
#include "io/cloud_fields.hpp"
#include "io/file_bytes.hpp"
#include "io/io_error.hpp"
#include "io/scalar.hpp"
#include "io/text.hpp"
#include "relief/io/cloud_io.hpp"

namespace relief::io {
namespace {

enum class Format { ascii, binary_little_endian, binary_big_endian };

struct Property {
  Scalar type;                       // the value type, or the item type of a list
  std::optional<Scalar> list_count;  // set for "property list <count> <item> name"
  int channel = -1;                  // index in Cloud::fields; -1 when not kept
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
  std::vector<std::string> property_names;
  std::size_t line = 0;

  // The fewest bytes (binary) or tokens (ascii) one instance can take: lists may be empty.
  std::size_t min_bytes() const {
    std::size_t n = 0;
    for (const auto& p : properties) n += scalar_size(p.list_count ? *p.list_count : p.type);
    return n;
  }
};

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  std::vector<std::string> fields;
  std::size_t end_line = 0;     // line of end_header
  std::size_t body_offset = 0;  // first byte after end_header
};

Header parse_header(std::string_view bytes, const std::string& name) {
  LineReader lines(bytes);
  std::string_view line;
  if (!lines.next(line) || line != "ply") fail_at_line(name, 1, "not a PLY file (no 'ply' line)");

  Header h;
  bool have_format = false;
  bool ended = false;
  std::vector<std::string_view> tokens;
  while (!ended && lines.next(line)) {
    split_tokens(line, tokens);
    const std::size_t number = lines.line_number();
    auto bad = [&](const std::string& message) { fail_at_line(name, number, message); };
    if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info") continue;
    const std::string_view key = tokens[0];
    if (key == "format") {
      if (tokens.size() != 3) bad("format needs a type and a version");
      if (tokens[1] == "ascii")
        h.format = Format::ascii;
      else if (tokens[1] == "binary_little_endian")
        h.format = Format::binary_little_endian;
      else if (tokens[1] == "binary_big_endian")
        h.format = Format::binary_big_endian;
      else
        bad("unknown PLY format " + quote_token(tokens[1]));
      have_format = true;
    } else if (key == "element") {
      std::uint64_t count = 0;
      if (tokens.size() != 3) bad("element needs a name and a count");
      if (!parse_unsigned(tokens[2], count) || count > std::numeric_limits<std::size_t>::max())
        bad("element count " + quote_token(tokens[2]) + " is not a non-negative integer");
      h.elements.push_back(
          {std::string(tokens[1]), static_cast<std::size_t>(count), {}, {}, number});
    } else if (key == "property") {
      if (h.elements.empty()) bad("property before any element");
      Property p{Scalar::f32, std::nullopt, -1};
      std::string_view property_name;
      if (tokens.size() == 5 && tokens[1] == "list") {
        const auto count = ply_scalar(tokens[2]);
        const auto item = ply_scalar(tokens[3]);
        if (!count || !is_integer(*count))
          bad("list count type " + quote_token(tokens[2]) + " is not an integer type");
        if (!item) bad("unknown PLY type " + quote_token(tokens[3]));
        p = {*item, *count, -1};
        property_name = tokens[4];
      } else if (tokens.size() == 3) {
        const auto type = ply_scalar(tokens[1]);
        if (!type) bad("unknown PLY type " + quote_token(tokens[1]));
        p.type = *type;
        property_name = tokens[2];
      } else {
        bad("property needs a type and a name");
      }
      if (h.elements.back().properties.size() == kMaxValuesPerPoint)
        bad("more than " + std::to_string(kMaxValuesPerPoint) + " properties in one element");
      h.elements.back().properties.push_back(p);
      // Lists cannot be channels; an empty name tells order_channels to drop them.
      h.elements.back().property_names.push_back(p.list_count ? "" : std::string(property_name));
    } else if (key == "end_header") {
      ended = true;
    } else {
      bad("unknown PLY header entry " + quote_token(key));
    }
  }
  if (!ended) fail_at_line(name, lines.line_number(), "no end_header line");
  if (!have_format) fail_at_line(name, lines.line_number(), "no format line");
  h.end_line = lines.line_number();
  h.body_offset = lines.offset();

  Element* vertex = nullptr;
  for (auto& e : h.elements)
    if (e.name == "vertex") {
      if (vertex) fail_at_line(name, e.line, "second vertex element");
      vertex = &e;
    }
  if (!vertex) fail_at_line(name, h.end_line, "no vertex element");
  const auto channel =
      order_channels(vertex->property_names, h.fields, name + ":" + std::to_string(vertex->line));
  for (std::size_t i = 0; i < channel.size(); ++i) vertex->properties[i].channel = channel[i];
  return h;
}

// A list length read from the file: a non-negative integer of at most 2^32 - 1 (a PLY list of
// more items could not be addressed by most writers' counts). Throws naming what is wrong.
std::size_t list_length(double value, const std::function<void(const std::string&)>& bad) {
  if (!(value >= 0.0)) bad("negative list length " + format_number(value));
  if (value != std::floor(value)) bad("list length " + format_number(value) + " is not an integer");
  if (value > static_cast<double>(std::numeric_limits<std::uint32_t>::max()))
    bad("list length " + format_number(value) + " is more than 2^32 - 1");
  return static_cast<std::size_t>(value);
}

void read_binary(std::string_view bytes, const std::string& name, const Header& h, Cloud& cloud) {
  const bool big_endian = h.format == Format::binary_big_endian;
  ByteReader reader(bytes.substr(h.body_offset), name, h.body_offset);
  const std::size_t channels = h.fields.size();
  for (const Element& e : h.elements) {
    const std::size_t min_bytes = e.min_bytes();
    if (min_bytes == 0) continue;  // no properties: nothing stored, however many instances
    reader.require(e.count, min_bytes, "element " + quote_token(e.name));
    const bool is_vertex = e.name == "vertex";
    if (is_vertex) cloud.data.assign(e.count * channels, 0.0f);
    for (std::size_t i = 0; i < e.count; ++i) {
      float* out = is_vertex ? cloud.data.data() + i * channels : nullptr;
      for (const Property& p : e.properties) {
        if (p.list_count) {
          const std::size_t at = reader.offset();
          const std::size_t n = list_length(reader.read(*p.list_count, big_endian, "list length"),
                                            [&](const std::string& m) { fail_at_byte(name, at, m); });
          reader.require(n, scalar_size(p.type), "list");
          reader.take(n * scalar_size(p.type), "list");
        } else {
          const double v = reader.read(p.type, big_endian, e.name.c_str());
          if (out && p.channel >= 0) out[p.channel] = to_float(v);
        }
      }
    }
  }
  // Bytes after the last element are ignored, like trailing bytes of a PCD body.
}

void read_ascii(std::string_view bytes, const std::string& name, const Header& h, Cloud& cloud) {
  LineReader lines(bytes, h.body_offset);
  std::string_view line;
  std::vector<std::string_view> tokens;
  auto line_number = [&] { return h.end_line + lines.line_number(); };
  // The next line that holds anything; false at the end of the file.
  auto next_line = [&] {
    while (lines.next(line)) {
      split_tokens(line, tokens);
      if (!tokens.empty()) return true;
    }
    return false;
  };
  const std::size_t channels = h.fields.size();
  for (const Element& e : h.elements) {
    const std::size_t min_tokens = e.properties.size();
    if (min_tokens == 0) continue;
    const bool is_vertex = e.name == "vertex";
    // The count is only trusted as far as the text can hold that many: each token needs at
    // least a character and a separator. A larger count fails below at the end of the data.
    const std::size_t most = (bytes.size() - h.body_offset + 1) / (2 * min_tokens);
    if (is_vertex) cloud.data.reserve(std::min(e.count, most) * channels);
    for (std::size_t i = 0; i < e.count; ++i) {
      if (!next_line())
        fail_at_line(name, line_number(),
                     "truncated: " + std::to_string(i) + " of " + std::to_string(e.count) + " " +
                         e.name + " items");
      float* out = nullptr;
      if (is_vertex) {
        cloud.data.resize(cloud.data.size() + channels, 0.0f);
        out = cloud.data.data() + i * channels;
      }
      std::size_t t = 0;
      auto next_token = [&]() {
        if (t >= tokens.size())
          fail_at_line(name, line_number(), "too few values for element " + quote_token(e.name));
        return tokens[t++];
      };
      auto not_a_number = [&](std::string_view token) {
        fail_at_line(name, line_number(), quote_token(token) + " is not a number");
      };
      for (const Property& p : e.properties) {
        const std::string_view token = next_token();
        if (p.list_count) {
          double length = 0.0;
          if (!parse_double(token, length)) not_a_number(token);
          const std::size_t n = list_length(length, [&](const std::string& m) {
            fail_at_line(name, line_number(), m + " (" + quote_token(token) + ")");
          });
          if (n > tokens.size() - t)
            fail_at_line(name, line_number(), "list longer than its line");
          for (std::size_t k = 0; k < n; ++k) {
            double item = 0.0;
            if (const auto v = next_token(); !parse_double(v, item)) not_a_number(v);
          }
        } else {
          float v = 0.0f;
          if (!parse_float(token, v)) not_a_number(token);
          if (out && p.channel >= 0) out[p.channel] = v;
        }
      }
      if (t != tokens.size())
        fail_at_line(name, line_number(),
                     "expected " + std::to_string(t) + " values for element " +
                         quote_token(e.name) + ", found " + std::to_string(tokens.size()));
    }
  }
  if (next_line()) fail_at_line(name, line_number(), "data after the last element");
}

}  // namespace

Cloud parse_ply(const std::string& bytes, const std::string& name, const ReadLimits& limits) {
  const Header h = parse_header(bytes, name);
  for (const Element& e : h.elements)
    if (e.name == "vertex") check_point_count(e.count, limits, name + ":" + std::to_string(e.line));
  Cloud cloud;
  cloud.fields = h.fields;
  if (h.format == Format::ascii)
    read_ascii(bytes, name, h, cloud);
  else
    read_binary(bytes, name, h, cloud);
  return cloud;
}

Cloud read_ply(const std::filesystem::path& path, const ReadLimits& limits) {
  return parse_ply(read_file_bytes(path), path.string(), limits);
}

void write_ply(const std::filesystem::path& path, const Cloud& cloud, bool binary) {
  check_writable(cloud, path.string());
  const std::size_t channels = cloud.channels();
  const std::size_t points = cloud.size();
  std::string out = "ply\nformat ";
  out += binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment written by relief\nelement vertex " + std::to_string(points) + "\n";
  for (const auto& f : cloud.fields) out += "property float " + f + "\n";
  out += "end_header\n";
  if (binary) {
    out.reserve(out.size() + cloud.data.size() * sizeof(float));
    for (const float v : cloud.data) append_little_endian(out, v);
  } else {
    for (std::size_t i = 0; i < points; ++i) {
      for (std::size_t c = 0; c < channels; ++c) {
        if (c > 0) out += ' ';
        out += format_number(cloud.data[i * channels + c]);
      }
      out += '\n';
    }
  }
  write_file_bytes(path, out);
}

}  // namespace relief::io
