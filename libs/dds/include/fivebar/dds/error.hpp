#pragma once

#include <dds/dds.h>

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fivebar::dds {

/// Every return code of the Cyclone DDS C API (dds/ddsrt/retcode.h).
enum class Retcode : dds_return_t {
  ok = DDS_RETCODE_OK,
  error = DDS_RETCODE_ERROR,
  unsupported = DDS_RETCODE_UNSUPPORTED,
  bad_parameter = DDS_RETCODE_BAD_PARAMETER,
  precondition_not_met = DDS_RETCODE_PRECONDITION_NOT_MET,
  out_of_resources = DDS_RETCODE_OUT_OF_RESOURCES,
  not_enabled = DDS_RETCODE_NOT_ENABLED,
  immutable_policy = DDS_RETCODE_IMMUTABLE_POLICY,
  inconsistent_policy = DDS_RETCODE_INCONSISTENT_POLICY,
  already_deleted = DDS_RETCODE_ALREADY_DELETED,
  timeout = DDS_RETCODE_TIMEOUT,
  no_data = DDS_RETCODE_NO_DATA,
  illegal_operation = DDS_RETCODE_ILLEGAL_OPERATION,
  not_allowed_by_security = DDS_RETCODE_NOT_ALLOWED_BY_SECURITY,
  in_progress = DDS_RETCODE_IN_PROGRESS,
  try_again = DDS_RETCODE_TRY_AGAIN,
  interrupted = DDS_RETCODE_INTERRUPTED,
  not_allowed = DDS_RETCODE_NOT_ALLOWED,
  host_not_found = DDS_RETCODE_HOST_NOT_FOUND,
  no_network = DDS_RETCODE_NO_NETWORK,
  no_connection = DDS_RETCODE_NO_CONNECTION,
  not_enough_space = DDS_RETCODE_NOT_ENOUGH_SPACE,
  out_of_range = DDS_RETCODE_OUT_OF_RANGE,
  not_found = DDS_RETCODE_NOT_FOUND,
};

/// All return codes, for tables and tests.
inline constexpr std::array kAllRetcodes{Retcode::ok,
                                         Retcode::error,
                                         Retcode::unsupported,
                                         Retcode::bad_parameter,
                                         Retcode::precondition_not_met,
                                         Retcode::out_of_resources,
                                         Retcode::not_enabled,
                                         Retcode::immutable_policy,
                                         Retcode::inconsistent_policy,
                                         Retcode::already_deleted,
                                         Retcode::timeout,
                                         Retcode::no_data,
                                         Retcode::illegal_operation,
                                         Retcode::not_allowed_by_security,
                                         Retcode::in_progress,
                                         Retcode::try_again,
                                         Retcode::interrupted,
                                         Retcode::not_allowed,
                                         Retcode::host_not_found,
                                         Retcode::no_network,
                                         Retcode::no_connection,
                                         Retcode::not_enough_space,
                                         Retcode::out_of_range,
                                         Retcode::not_found};

/// The code of a C API result: ok for any rc >= 0 (entity handles, counts), error for an unknown
/// code.
Retcode to_retcode(dds_return_t rc) noexcept;
/// "DDS_RETCODE_TIMEOUT" and so on; never allocates.
std::string_view retcode_name(Retcode code) noexcept;

/// A failed DDS call: what was attempted, the code's name and Cyclone's text.
class Error : public std::runtime_error {
 public:
  Error(Retcode code, dds_return_t rc, std::string_view what);
  Retcode code() const noexcept { return code_; }
  dds_return_t raw() const noexcept { return raw_; }  ///< the C API value as returned

 private:
  Retcode code_;
  dds_return_t raw_;
};

/// One exception type per code: catch `CodeError<Retcode::timeout>` or the base Error.
template <Retcode C>
class CodeError : public Error {
 public:
  CodeError(dds_return_t rc, std::string_view what) : Error(C, rc, what) {}
};
using TimeoutError = CodeError<Retcode::timeout>;
using BadParameterError = CodeError<Retcode::bad_parameter>;
using PreconditionError = CodeError<Retcode::precondition_not_met>;
using InconsistentPolicyError = CodeError<Retcode::inconsistent_policy>;
using OutOfResourcesError = CodeError<Retcode::out_of_resources>;

/// Throws the CodeError of rc with `what` as context.
[[noreturn]] void throw_error(dds_return_t rc, std::string_view what);

/// Setup paths: returns rc when rc >= 0, throws the typed Error otherwise.
inline dds_return_t check(dds_return_t rc, std::string_view what) {
  if (rc < 0) throw_error(rc, what);
  return rc;
}

/// Cyclic paths: the code, no exception, no allocation.
[[nodiscard]] inline Retcode status(dds_return_t rc) noexcept {
  return to_retcode(rc);
}

/// Error for misuse of this layer that is not a DDS return code (bad names, bounds).
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace fivebar::dds
