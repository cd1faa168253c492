#include "fivebar/dds/error.hpp"

#include <string>

namespace fivebar::dds {
namespace {

template <Retcode C>
[[noreturn]] void raise(dds_return_t rc, std::string_view what) {
  throw CodeError<C>(rc, what);
}

}  // namespace

Retcode to_retcode(dds_return_t rc) noexcept {
  if (rc >= 0) return Retcode::ok;
  for (Retcode code : kAllRetcodes) {
    if (static_cast<dds_return_t>(code) == rc) return code;
  }
  return Retcode::error;
}

std::string_view retcode_name(Retcode code) noexcept {
  switch (code) {
    case Retcode::ok:
      return "DDS_RETCODE_OK";
    case Retcode::error:
      return "DDS_RETCODE_ERROR";
    case Retcode::unsupported:
      return "DDS_RETCODE_UNSUPPORTED";
    case Retcode::bad_parameter:
      return "DDS_RETCODE_BAD_PARAMETER";
    case Retcode::precondition_not_met:
      return "DDS_RETCODE_PRECONDITION_NOT_MET";
    case Retcode::out_of_resources:
      return "DDS_RETCODE_OUT_OF_RESOURCES";
    case Retcode::not_enabled:
      return "DDS_RETCODE_NOT_ENABLED";
    case Retcode::immutable_policy:
      return "DDS_RETCODE_IMMUTABLE_POLICY";
    case Retcode::inconsistent_policy:
      return "DDS_RETCODE_INCONSISTENT_POLICY";
    case Retcode::already_deleted:
      return "DDS_RETCODE_ALREADY_DELETED";
    case Retcode::timeout:
      return "DDS_RETCODE_TIMEOUT";
    case Retcode::no_data:
      return "DDS_RETCODE_NO_DATA";
    case Retcode::illegal_operation:
      return "DDS_RETCODE_ILLEGAL_OPERATION";
    case Retcode::not_allowed_by_security:
      return "DDS_RETCODE_NOT_ALLOWED_BY_SECURITY";
    case Retcode::in_progress:
      return "DDS_RETCODE_IN_PROGRESS";
    case Retcode::try_again:
      return "DDS_RETCODE_TRY_AGAIN";
    case Retcode::interrupted:
      return "DDS_RETCODE_INTERRUPTED";
    case Retcode::not_allowed:
      return "DDS_RETCODE_NOT_ALLOWED";
    case Retcode::host_not_found:
      return "DDS_RETCODE_HOST_NOT_FOUND";
    case Retcode::no_network:
      return "DDS_RETCODE_NO_NETWORK";
    case Retcode::no_connection:
      return "DDS_RETCODE_NO_CONNECTION";
    case Retcode::not_enough_space:
      return "DDS_RETCODE_NOT_ENOUGH_SPACE";
    case Retcode::out_of_range:
      return "DDS_RETCODE_OUT_OF_RANGE";
    case Retcode::not_found:
      return "DDS_RETCODE_NOT_FOUND";
  }
  return "DDS_RETCODE_UNKNOWN";
}

Error::Error(Retcode code, dds_return_t rc, std::string_view what)
    : std::runtime_error(std::string(what) + ": " + std::string(retcode_name(code)) + " (" +
                         (static_cast<dds_return_t>(code) == rc
                              ? std::string(dds_strretcode(rc))
                              : "unknown return code " + std::to_string(rc)) +
                         ")"),
      code_(code),
      raw_(rc) {}

void throw_error(dds_return_t rc, std::string_view what) {
  switch (to_retcode(rc)) {
    case Retcode::ok:
      throw Error(Retcode::ok, rc, std::string(what) + " (success thrown as error)");
    case Retcode::error:
      raise<Retcode::error>(rc, what);
    case Retcode::unsupported:
      raise<Retcode::unsupported>(rc, what);
    case Retcode::bad_parameter:
      raise<Retcode::bad_parameter>(rc, what);
    case Retcode::precondition_not_met:
      raise<Retcode::precondition_not_met>(rc, what);
    case Retcode::out_of_resources:
      raise<Retcode::out_of_resources>(rc, what);
    case Retcode::not_enabled:
      raise<Retcode::not_enabled>(rc, what);
    case Retcode::immutable_policy:
      raise<Retcode::immutable_policy>(rc, what);
    case Retcode::inconsistent_policy:
      raise<Retcode::inconsistent_policy>(rc, what);
    case Retcode::already_deleted:
      raise<Retcode::already_deleted>(rc, what);
    case Retcode::timeout:
      raise<Retcode::timeout>(rc, what);
    case Retcode::no_data:
      raise<Retcode::no_data>(rc, what);
    case Retcode::illegal_operation:
      raise<Retcode::illegal_operation>(rc, what);
    case Retcode::not_allowed_by_security:
      raise<Retcode::not_allowed_by_security>(rc, what);
    case Retcode::in_progress:
      raise<Retcode::in_progress>(rc, what);
    case Retcode::try_again:
      raise<Retcode::try_again>(rc, what);
    case Retcode::interrupted:
      raise<Retcode::interrupted>(rc, what);
    case Retcode::not_allowed:
      raise<Retcode::not_allowed>(rc, what);
    case Retcode::host_not_found:
      raise<Retcode::host_not_found>(rc, what);
    case Retcode::no_network:
      raise<Retcode::no_network>(rc, what);
    case Retcode::no_connection:
      raise<Retcode::no_connection>(rc, what);
    case Retcode::not_enough_space:
      raise<Retcode::not_enough_space>(rc, what);
    case Retcode::out_of_range:
      raise<Retcode::out_of_range>(rc, what);
    case Retcode::not_found:
      raise<Retcode::not_found>(rc, what);
  }
  raise<Retcode::error>(rc, what);
}

}  // namespace fivebar::dds
