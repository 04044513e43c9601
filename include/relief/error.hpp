#pragma once
// relief's one public error type. Every function that rejects its input throws it, with a
// message that names the offending key, value, file or position.
#include <stdexcept>
#include <string>

namespace relief {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace relief
