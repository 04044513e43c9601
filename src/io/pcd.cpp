// PCD v0.7 (and the older v0.5/v0.6 headers without COUNT or POINTS): ascii, binary and
// binary_compressed bodies, as PCL writes them (https://pointclouds.org/documentation/
// tutorials/pcd_file_format.html). Every field becomes a float channel.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/byte_reader.hpp"
#include "io/cloud_fields.hpp"
#include "io/file_bytes.hpp"
#include "io/io_error.hpp"
#include "io/lzf.hpp"
#include "io/scalar.hpp"
#include "io/text.hpp"
#include "relief/io/cloud_io.hpp"

namespace relief::io {
namespace {

enum class Body { ascii, binary, binary_compressed };

// One value of a point: COUNT > 1 fields contribute several.
struct Slot {
  Scalar type;
  int channel;               // index in Cloud::fields, -1 for PCL's "_" padding
  std::size_t offset;        // bytes from the start of the point
  std::size_t field_offset;  // bytes from the start of the point to its field
  std::size_t field_bytes;   // SIZE * COUNT of its field
};

struct Header {
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
  std::vector<Slot> slots;
  std::vector<std::string> fields;
  std::size_t point_size = 0;
  std::size_t points = 0;
  Body body = Body::ascii;
  std::size_t data_line = 0;    // line of the DATA entry
  std::size_t body_offset = 0;  // first byte after the DATA line
};

std::size_t to_size(std::string_view token, const std::string& where, const char* what) {
  std::uint64_t v = 0;
  if (!parse_unsigned(token, v) || v > std::numeric_limits<std::size_t>::max())
    fail(where, std::string(what) + " " + quote_token(token) + " is not a non-negative integer");
  return static_cast<std::size_t>(v);
}

// VIEWPOINT tx ty tz qw qx qy qz: the frame the points are in (Cloud::viewpoint).
std::array<double, 7> read_viewpoint(const std::vector<std::string_view>& values, const std::string& where) {
  std::array<double, 7> v{};
  bool ok = values.size() == v.size();
  for (std::size_t k = 0; ok && k < v.size(); ++k) ok = parse_double(values[k], v[k]) && std::isfinite(v[k]);
  if (!ok) fail(where, "VIEWPOINT needs 7 finite numbers: tx ty tz qw qx qy qz");
  return v;
}

// The header's entries as written, before any checks across entries.
struct Entries {
  using Tokens = std::vector<std::string_view>;
  std::optional<Tokens> names, sizes, types, counts;
  std::optional<std::size_t> width, height, points;
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
  std::size_t fields_line = 0;
  Body body = Body::ascii;
  std::size_t data_line = 0;    // line of the DATA entry, the header's last
  std::size_t body_offset = 0;  // first byte after the DATA line
};

Entries read_entries(std::string_view bytes, const std::string& name) {
  using Tokens = Entries::Tokens;
  Entries e;
  std::optional<Body> body;
  LineReader lines(bytes);
  std::string_view line;
  Tokens tokens;
  while (!body && lines.next(line)) {
    split_tokens(line, tokens);
    if (tokens.empty() || tokens[0].front() == '#') continue;
    const std::string where = name + ":" + std::to_string(lines.line_number());
    const std::string_view key = tokens[0];
    const Tokens values(tokens.begin() + 1, tokens.end());
    auto one_size = [&](std::optional<std::size_t>& out) {
      if (values.size() != 1) fail(where, std::string(key) + " needs one value");
      out = to_size(values[0], where, std::string(key).c_str());
    };
    if (key == "VERSION") {
      continue;
    } else if (key == "VIEWPOINT") {
      e.viewpoint = read_viewpoint(values, where);
    } else if (key == "FIELDS" || key == "COLUMNS") {  // COLUMNS: the v0.5 spelling
      e.names = values;
      e.fields_line = lines.line_number();
    } else if (key == "SIZE") {
      e.sizes = values;
    } else if (key == "TYPE") {
      e.types = values;
    } else if (key == "COUNT") {
      e.counts = values;
    } else if (key == "WIDTH") {
      one_size(e.width);
    } else if (key == "HEIGHT") {
      one_size(e.height);
    } else if (key == "POINTS") {
      one_size(e.points);
    } else if (key == "DATA") {
      if (values.size() == 1 && values[0] == "ascii")
        body = Body::ascii;
      else if (values.size() == 1 && values[0] == "binary")
        body = Body::binary;
      else if (values.size() == 1 && values[0] == "binary_compressed")
        body = Body::binary_compressed;
      else
        fail(where, "DATA must be ascii, binary or binary_compressed");
    } else {
      fail(where, "unknown PCD header entry " + quote_token(key));
    }
  }
  if (!body)
    fail_at_line(name, std::max<std::size_t>(1, lines.line_number()),
                 "no DATA line; not a PCD file?");
  e.body = *body;
  e.data_line = lines.line_number();
  e.body_offset = lines.offset();
  return e;
}

// Checks the entries against each other and lays out where each value of a point lies.
Header parse_header(std::string_view bytes, const std::string& name) {
  const Entries e = read_entries(bytes, name);
  Header h;
  h.viewpoint = e.viewpoint;
  h.body = e.body;
  h.data_line = e.data_line;
  h.body_offset = e.body_offset;
  const std::string at_fields = name + ":" + std::to_string(e.fields_line);
  const std::string at_data = name + ":" + std::to_string(h.data_line);
  if (!e.names || e.names->empty()) fail(at_data, "no FIELDS in the PCD header");
  const std::size_t n = e.names->size();
  if (!e.sizes || e.sizes->size() != n) fail(at_fields, "SIZE needs one entry per field");
  if (e.types && e.types->size() != n) fail(at_fields, "TYPE needs one entry per field");
  if (e.counts && e.counts->size() != n) fail(at_fields, "COUNT needs one entry per field");

  // Points: POINTS, else WIDTH * HEIGHT (old headers); both present must agree.
  const std::size_t rows = e.height.value_or(1);
  std::optional<std::size_t> grid;
  if (e.width) {
    if (rows != 0 && *e.width > std::numeric_limits<std::size_t>::max() / rows)
      fail(at_data, "WIDTH * HEIGHT overflows");
    grid = *e.width * rows;
  }
  if (!e.points && !grid) fail(at_data, "neither POINTS nor WIDTH in the PCD header");
  if (e.points && grid && *e.points != *grid)
    fail(at_data, "POINTS " + std::to_string(*e.points) +
                      " is not WIDTH * HEIGHT = " + std::to_string(*grid));
  h.points = e.points ? *e.points : *grid;

  std::vector<std::string> channel_names;
  struct Field {
    Scalar type;
    std::size_t count;
  };
  std::vector<Field> file_fields;
  std::size_t values_per_point = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string field((*e.names)[i]);
    const std::size_t size = to_size((*e.sizes)[i], at_fields, "SIZE");
    const std::string_view kind = e.types ? (*e.types)[i] : std::string_view("F");
    const std::size_t count = e.counts ? to_size((*e.counts)[i], at_fields, "COUNT") : 1;
    const auto type = kind.size() == 1 ? pcd_scalar(kind[0], size) : std::nullopt;
    if (!type)
      fail(at_fields, "field " + quote_token(field) + ": unsupported TYPE " + quote_token(kind) +
                          " SIZE " + std::to_string(size));
    if (count == 0) fail(at_fields, "field " + quote_token(field) + " has COUNT 0");
    // Each value of a point costs at least a byte of the file (or one name in memory), so a
    // COUNT larger than the whole file is a lie; checking it bounds what we allocate below.
    if (count > bytes.size() - values_per_point)
      fail(at_fields, "field " + quote_token(field) + ": COUNT " + std::to_string(count) +
                          " is larger than the file");
    // Each value is a channel name and a slot below, so the total is capped before any exists.
    if (count > kMaxValuesPerPoint - values_per_point)
      fail(at_fields, "field " + quote_token(field) + ": COUNT " + std::to_string(count) +
                          " takes the values per point past " + std::to_string(kMaxValuesPerPoint));
    values_per_point += count;
    if ((field == "x" || field == "y" || field == "z") && count != 1)
      fail(at_fields, "field " + field + " must have COUNT 1");
    for (std::size_t k = 0; k < count; ++k)
      channel_names.push_back(field == "_" ? std::string()
                              : count == 1 ? field
                                           : field + "_" + std::to_string(k));
    file_fields.push_back({*type, count});
  }
  const std::vector<int> channel = order_channels(channel_names, h.fields, at_fields);

  std::size_t value = 0;
  for (const Field& f : file_fields) {
    const std::size_t size = scalar_size(f.type);
    const std::size_t field_bytes = size * f.count;  // count <= file size, cannot overflow
    for (std::size_t k = 0; k < f.count; ++k, ++value)
      h.slots.push_back(
          {f.type, channel[value], h.point_size + k * size, h.point_size, field_bytes});
    h.point_size += field_bytes;
  }
  return h;
}

void read_ascii(std::string_view bytes, const std::string& name, const Header& h, Cloud& cloud) {
  const std::size_t per_point = h.slots.size();
  const std::size_t channels = h.fields.size();
  // POINTS is only trusted as far as the text can hold that many: each value needs at least a
  // character and a separator. A header that claims more fails below at the end of the data.
  const std::size_t most = (bytes.size() - h.body_offset + 1) / (2 * per_point);
  cloud.data.reserve(std::min(h.points, most) * channels);

  LineReader lines(bytes, h.body_offset);
  std::string_view line;
  std::vector<std::string_view> tokens;
  const std::size_t line_base = h.data_line;
  std::size_t point = 0;
  while (lines.next(line)) {
    const std::size_t line_number = line_base + lines.line_number();
    split_tokens(line, tokens);
    if (tokens.empty()) continue;
    if (point == h.points)
      fail_at_line(name, line_number,
                   "more points than the " + std::to_string(h.points) + " the header declares");
    if (tokens.size() != per_point)
      fail_at_line(name, line_number,
                   "expected " + std::to_string(per_point) + " values, found " +
                       std::to_string(tokens.size()));
    cloud.data.resize(cloud.data.size() + channels, 0.0f);
    float* out = cloud.data.data() + point * channels;
    for (std::size_t i = 0; i < per_point; ++i) {
      float v = 0.0f;
      if (!parse_float(tokens[i], v))
        fail_at_line(name, line_number, quote_token(tokens[i]) + " is not a number");
      if (h.slots[i].channel >= 0) out[h.slots[i].channel] = v;
    }
    ++point;
  }
  if (point != h.points)
    fail_at_line(
        name, line_base + lines.line_number(),
        "truncated: " + std::to_string(point) + " of " + std::to_string(h.points) + " points");
}

// Decodes points from `data`, where value (point i, slot s) lies at base(s) + i * stride(s).
template <typename Base, typename Stride>
void decode_points(std::string_view data, const Header& h, Cloud& cloud, Base base, Stride stride) {
  const std::size_t channels = h.fields.size();
  cloud.data.assign(h.points * channels, 0.0f);
  if (h.points == 0) return;  // data() may be null; even null + offset is undefined
  for (const Slot& s : h.slots) {
    if (s.channel < 0) continue;
    const char* p = data.data() + base(s);
    const std::size_t step = stride(s);
    float* out = cloud.data.data() + s.channel;
    for (std::size_t i = 0; i < h.points; ++i, p += step, out += channels)
      *out = to_float(decode_scalar(p, s.type, false));
  }
}

std::size_t body_bytes(const Header& h, const ByteReader& reader) {
  if (h.points > std::numeric_limits<std::size_t>::max() / h.point_size)
    reader.fail("POINTS " + std::to_string(h.points) + " overflows the data size");
  return h.points * h.point_size;
}

void read_binary(std::string_view bytes, const std::string& name, const Header& h, Cloud& cloud) {
  ByteReader reader(bytes.substr(h.body_offset), name, h.body_offset);
  reader.require(h.points, h.point_size, "POINTS " + std::to_string(h.points));
  // Bytes after the last point are ignored, as PCL does: some writers pad the file.
  const std::string_view data = reader.take(body_bytes(h, reader), "points");
  decode_points(
      data, h, cloud, [](const Slot& s) { return s.offset; },
      [&h](const Slot&) { return h.point_size; });
}

void read_compressed(std::string_view bytes, const std::string& name, const Header& h,
                     Cloud& cloud) {
  ByteReader reader(bytes.substr(h.body_offset), name, h.body_offset);
  const auto compressed =
      static_cast<std::size_t>(reader.read(Scalar::u32, false, "compressed size"));
  const auto uncompressed =
      static_cast<std::size_t>(reader.read(Scalar::u32, false, "uncompressed size"));
  const std::size_t expected = body_bytes(h, reader);
  if (uncompressed != expected)
    reader.fail("uncompressed size " + std::to_string(uncompressed) + " is not POINTS * " +
                std::to_string(h.point_size) + " bytes = " + std::to_string(expected));
  // Checked before lzf_decompress allocates `uncompressed` bytes.
  if (uncompressed / lzf_max_expansion > compressed)
    reader.fail("uncompressed size " + std::to_string(uncompressed) + " is impossible for " +
                std::to_string(compressed) + " compressed bytes");
  const std::size_t data_offset = reader.offset();
  const auto data = lzf_decompress(reader.take(compressed, "compressed data"), uncompressed);
  if (!data) fail_at_byte(name, data_offset, "corrupt LZF data");
  // Compressed bodies store each field's values for all points together (structure of arrays):
  // field f's block starts after POINTS copies of the fields before it.
  decode_points(
      *data, h, cloud,
      [&h](const Slot& s) { return h.points * s.field_offset + (s.offset - s.field_offset); },
      [](const Slot& s) { return s.field_bytes; });
}

std::string header_text(const Cloud& cloud, const char* data) {
  const std::size_t n = cloud.channels();
  std::string fields, sizes, types, counts;
  for (const auto& f : cloud.fields) {
    fields += " " + f;
    sizes += " 4";
    types += " F";
    counts += " 1";
  }
  std::string viewpoint;
  for (const double v : cloud.viewpoint) {
    viewpoint += ' ';
    viewpoint += format_number(v);
  }
  const std::string points = std::to_string(n == 0 ? 0 : cloud.data.size() / n);
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + fields + "\nSIZE" +
         sizes + "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " + points +
         "\nHEIGHT 1\nVIEWPOINT" + viewpoint + "\nPOINTS " + points + "\nDATA " + data + "\n";
}

}  // namespace

Cloud parse_pcd(const std::string& bytes, const std::string& name, const ReadLimits& limits) {
  const Header h = parse_header(bytes, name);
  check_point_count(h.points, limits, name + ":" + std::to_string(h.data_line));
  Cloud cloud;
  cloud.fields = h.fields;
  cloud.viewpoint = h.viewpoint;
  switch (h.body) {
    case Body::ascii:
      read_ascii(bytes, name, h, cloud);
      break;
    case Body::binary:
      read_binary(bytes, name, h, cloud);
      break;
    case Body::binary_compressed:
      read_compressed(bytes, name, h, cloud);
      break;
  }
  return cloud;
}

Cloud read_pcd(const std::filesystem::path& path, const ReadLimits& limits) {
  return parse_pcd(read_file_bytes(path), path.string(), limits);
}

void write_pcd(const std::filesystem::path& path, const Cloud& cloud, PcdEncoding encoding) {
  check_writable(cloud, path.string());
  if (!std::all_of(cloud.viewpoint.begin(), cloud.viewpoint.end(), [](double v) { return std::isfinite(v); }))
    fail(path.string(), "cannot write a VIEWPOINT that is not finite");
  const std::size_t channels = cloud.channels();
  const std::size_t points = cloud.size();
  std::string out;
  switch (encoding) {
    case PcdEncoding::ascii:
      out = header_text(cloud, "ascii");
      for (std::size_t i = 0; i < points; ++i) {
        for (std::size_t c = 0; c < channels; ++c) {
          if (c > 0) out += ' ';
          out += format_number(cloud.data[i * channels + c]);
        }
        out += '\n';
      }
      break;
    case PcdEncoding::binary:
      out = header_text(cloud, "binary");
      out.reserve(out.size() + cloud.data.size() * sizeof(float));
      for (const float v : cloud.data) append_little_endian(out, v);
      break;
    case PcdEncoding::binary_compressed: {
      out = header_text(cloud, "binary_compressed");
      std::string soa;
      soa.reserve(cloud.data.size() * sizeof(float));
      for (std::size_t c = 0; c < channels; ++c)
        for (std::size_t i = 0; i < points; ++i)
          append_little_endian(soa, cloud.data[i * channels + c]);
      const std::string packed = lzf_compress(soa);
      if (soa.size() > std::numeric_limits<std::uint32_t>::max() ||
          packed.size() > std::numeric_limits<std::uint32_t>::max())
        fail(path.string(), "cloud too large for binary_compressed (4 GiB limit)");
      append_little_endian(out, static_cast<std::uint32_t>(packed.size()));
      append_little_endian(out, static_cast<std::uint32_t>(soa.size()));
      out += packed;
      break;
    }
  }
  write_file_bytes(path, out);
}

}  // namespace relief::io
