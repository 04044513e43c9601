#pragma once
// The numeric types that PCD and PLY fields use, decoded from raw bytes of either endianness.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace relief::io {

enum class Scalar { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };

inline std::size_t scalar_size(Scalar type) {
  switch (type) {
    case Scalar::i8:
    case Scalar::u8:
      return 1;
    case Scalar::i16:
    case Scalar::u16:
      return 2;
    case Scalar::i32:
    case Scalar::u32:
    case Scalar::f32:
      return 4;
    case Scalar::i64:
    case Scalar::u64:
    case Scalar::f64:
      return 8;
  }
  return 0;
}

inline bool is_integer(Scalar type) { return type != Scalar::f32 && type != Scalar::f64; }

// PCD describes a type as TYPE (F, U, I) plus SIZE (1, 2, 4, 8); F comes in sizes 4 and 8 only.
inline std::optional<Scalar> pcd_scalar(char kind, std::size_t size) {
  switch (kind) {
    case 'F':
      if (size == 4) return Scalar::f32;
      if (size == 8) return Scalar::f64;
      return std::nullopt;
    case 'U':
    case 'I': {
      const bool u = kind == 'U';
      if (size == 1) return u ? Scalar::u8 : Scalar::i8;
      if (size == 2) return u ? Scalar::u16 : Scalar::i16;
      if (size == 4) return u ? Scalar::u32 : Scalar::i32;
      if (size == 8) return u ? Scalar::u64 : Scalar::i64;
      return std::nullopt;
    }
    default:
      return std::nullopt;
  }
}

// PLY type names, both the original ones (char, uchar, ...) and the sized aliases (int8, ...).
inline std::optional<Scalar> ply_scalar(std::string_view name) {
  struct Entry {
    std::string_view name;
    Scalar type;
  };
  static constexpr Entry table[] = {
      {"char", Scalar::i8},     {"int8", Scalar::i8},    {"uchar", Scalar::u8},
      {"uint8", Scalar::u8},    {"short", Scalar::i16},  {"int16", Scalar::i16},
      {"ushort", Scalar::u16},  {"uint16", Scalar::u16}, {"int", Scalar::i32},
      {"int32", Scalar::i32},   {"uint", Scalar::u32},   {"uint32", Scalar::u32},
      {"int64", Scalar::i64},   {"uint64", Scalar::u64}, {"float", Scalar::f32},
      {"float32", Scalar::f32}, {"double", Scalar::f64}, {"float64", Scalar::f64}};
  for (const auto& e : table)
    if (e.name == name) return e.type;
  return std::nullopt;
}

// Reads one value of `type` from `p` (scalar_size(type) bytes, any alignment).
inline double decode_scalar(const char* p, Scalar type, bool big_endian) {
  unsigned char b[8];
  const std::size_t n = scalar_size(type);
  std::memcpy(b, p, n);
  if (big_endian != (std::endian::native == std::endian::big))
    for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
  auto as = [&b]<typename T>(T value) {
    std::memcpy(&value, b, sizeof(T));
    return static_cast<double>(value);
  };
  switch (type) {
    case Scalar::i8:
      return as(std::int8_t{});
    case Scalar::u8:
      return as(std::uint8_t{});
    case Scalar::i16:
      return as(std::int16_t{});
    case Scalar::u16:
      return as(std::uint16_t{});
    case Scalar::i32:
      return as(std::int32_t{});
    case Scalar::u32:
      return as(std::uint32_t{});
    case Scalar::i64:
      return as(std::int64_t{});
    case Scalar::u64:
      return as(std::uint64_t{});
    case Scalar::f32:
      return as(float{});
    case Scalar::f64:
      return as(double{});
  }
  return 0.0;
}

// double -> float without undefined behaviour: a finite double beyond float's range becomes ±inf
// instead of being converted (which the standard leaves undefined).
inline float to_float(double value) {
  constexpr double max = std::numeric_limits<float>::max();
  if (value > max) return std::numeric_limits<float>::infinity();
  if (value < -max) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

// Appends the little-endian bytes of an arithmetic value (the byte order relief writes).
template <typename T>
void append_little_endian(std::string& out, T value) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

}  // namespace relief::io
