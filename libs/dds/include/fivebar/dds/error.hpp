#pragma once

#include <dds/dds.h>

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fivebar::dds {

/// Every return code of the Cyclone DDS C API (dds/ddsrt/retcode.h).
enum class Retcode : dds_return_t {
  Ok = DDS_RETCODE_OK,
  Error = DDS_RETCODE_ERROR,
  Unsupported = DDS_RETCODE_UNSUPPORTED,
  BadParameter = DDS_RETCODE_BAD_PARAMETER,
  PreconditionNotMet = DDS_RETCODE_PRECONDITION_NOT_MET,
  OutOfResources = DDS_RETCODE_OUT_OF_RESOURCES,
  NotEnabled = DDS_RETCODE_NOT_ENABLED,
  ImmutablePolicy = DDS_RETCODE_IMMUTABLE_POLICY,
  InconsistentPolicy = DDS_RETCODE_INCONSISTENT_POLICY,
  AlreadyDeleted = DDS_RETCODE_ALREADY_DELETED,
  Timeout = DDS_RETCODE_TIMEOUT,
  NoData = DDS_RETCODE_NO_DATA,
  IllegalOperation = DDS_RETCODE_ILLEGAL_OPERATION,
  NotAllowedBySecurity = DDS_RETCODE_NOT_ALLOWED_BY_SECURITY,
  InProgress = DDS_RETCODE_IN_PROGRESS,
  TryAgain = DDS_RETCODE_TRY_AGAIN,
  Interrupted = DDS_RETCODE_INTERRUPTED,
  NotAllowed = DDS_RETCODE_NOT_ALLOWED,
  HostNotFound = DDS_RETCODE_HOST_NOT_FOUND,
  NoNetwork = DDS_RETCODE_NO_NETWORK,
  NoConnection = DDS_RETCODE_NO_CONNECTION,
  NotEnoughSpace = DDS_RETCODE_NOT_ENOUGH_SPACE,
  OutOfRange = DDS_RETCODE_OUT_OF_RANGE,
  NotFound = DDS_RETCODE_NOT_FOUND,
};

/// All return codes, for tables and tests.
inline constexpr std::array kAllRetcodes{Retcode::Ok,
                                         Retcode::Error,
                                         Retcode::Unsupported,
                                         Retcode::BadParameter,
                                         Retcode::PreconditionNotMet,
                                         Retcode::OutOfResources,
                                         Retcode::NotEnabled,
                                         Retcode::ImmutablePolicy,
                                         Retcode::InconsistentPolicy,
                                         Retcode::AlreadyDeleted,
                                         Retcode::Timeout,
                                         Retcode::NoData,
                                         Retcode::IllegalOperation,
                                         Retcode::NotAllowedBySecurity,
                                         Retcode::InProgress,
                                         Retcode::TryAgain,
                                         Retcode::Interrupted,
                                         Retcode::NotAllowed,
                                         Retcode::HostNotFound,
                                         Retcode::NoNetwork,
                                         Retcode::NoConnection,
                                         Retcode::NotEnoughSpace,
                                         Retcode::OutOfRange,
                                         Retcode::NotFound};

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

/// One exception type per code: catch `CodeError<Retcode::Timeout>` or the base Error.
template <Retcode C>
class CodeError : public Error {
 public:
  CodeError(dds_return_t rc, std::string_view what) : Error(C, rc, what) {}
};
using TimeoutError = CodeError<Retcode::Timeout>;
using BadParameterError = CodeError<Retcode::BadParameter>;
using PreconditionError = CodeError<Retcode::PreconditionNotMet>;
using InconsistentPolicyError = CodeError<Retcode::InconsistentPolicy>;
using OutOfResourcesError = CodeError<Retcode::OutOfResources>;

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
