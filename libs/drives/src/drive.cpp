#include "fivebar/drives/drive.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace fivebar::drives {

DriveStatus DriveStatus::failure(DriveCode code, const char* format, ...) noexcept {
  DriveStatus status;
  status.code = code;
  va_list arguments;
  va_start(arguments, format);
  std::vsnprintf(status.text.data(), status.text.size(), format, arguments);
  va_end(arguments);
  return status;
}

std::string_view DriveStatus::message() const noexcept {
  return {text.data(), strnlen(text.data(), text.size())};
}

}  // namespace fivebar::drives
