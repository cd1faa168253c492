#pragma once

#include <array>
#include <charconv>
#include <string>

namespace fivebar::model {

/// The shortest text that reads back as the same double.
inline std::string shortest(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

}  // namespace fivebar::model
