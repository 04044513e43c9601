#pragma once
// A bounds-checked cursor over the binary part of a file. Every read checks the remaining byte
// count first, so a file that lies about its sizes ends in a relief::Error, never a bad read.
#include <cstddef>
#include <string>
#include <string_view>

#include "io/io_error.hpp"
#include "io/scalar.hpp"

namespace relief::io {

class ByteReader {
 public:
  // `offset` is where `bytes` starts in the file, so that error messages give file offsets.
  ByteReader(std::string_view bytes, const std::string& name, std::size_t offset = 0)
      : bytes_(bytes), name_(name), base_(offset) {}

  std::size_t offset() const { return base_ + pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }

  // The next n bytes; `what` names them in the error when the file is too short.
  std::string_view take(std::size_t n, const char* what) {
    if (n > remaining())
      fail("truncated " + std::string(what) + ": needs " + std::to_string(n) + " bytes, " +
           std::to_string(remaining()) + " left");
    const std::string_view out = bytes_.substr(pos_, n);
    pos_ += n;
    return out;
  }

  double read(Scalar type, bool big_endian, const char* what) {
    return decode_scalar(take(scalar_size(type), what).data(), type, big_endian);
  }

  // Throws unless `count` items of at least `bytes_each` bytes can still follow. Called before
  // reserving memory for a count that the file declares.
  void require(std::size_t count, std::size_t bytes_each, const std::string& what) const {
    if (bytes_each != 0 && count > remaining() / bytes_each)
      fail(what + " needs " + std::to_string(count) + " x " + std::to_string(bytes_each) +
           " bytes but only " + std::to_string(remaining()) + " follow");
  }

  [[noreturn]] void fail(const std::string& message) const {
    fail_at_byte(name_, offset(), message);
  }

 private:
  std::string_view bytes_;
  std::string name_;
  std::size_t base_;
  std::size_t pos_ = 0;
};

}  // namespace relief::io
