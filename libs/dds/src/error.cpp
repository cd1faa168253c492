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
  if (rc >= 0) return Retcode::Ok;
  for (Retcode code : kAllRetcodes) {
    if (static_cast<dds_return_t>(code) == rc) return code;
  }
  return Retcode::Error;
}

std::string_view retcode_name(Retcode code) noexcept {
  switch (code) {
    case Retcode::Ok:
      return "DDS_RETCODE_OK";
    case Retcode::Error:
      return "DDS_RETCODE_ERROR";
    case Retcode::Unsupported:
      return "DDS_RETCODE_UNSUPPORTED";
    case Retcode::BadParameter:
      return "DDS_RETCODE_BAD_PARAMETER";
    case Retcode::PreconditionNotMet:
      return "DDS_RETCODE_PRECONDITION_NOT_MET";
    case Retcode::OutOfResources:
      return "DDS_RETCODE_OUT_OF_RESOURCES";
    case Retcode::NotEnabled:
      return "DDS_RETCODE_NOT_ENABLED";
    case Retcode::ImmutablePolicy:
      return "DDS_RETCODE_IMMUTABLE_POLICY";
    case Retcode::InconsistentPolicy:
      return "DDS_RETCODE_INCONSISTENT_POLICY";
    case Retcode::AlreadyDeleted:
      return "DDS_RETCODE_ALREADY_DELETED";
    case Retcode::Timeout:
      return "DDS_RETCODE_TIMEOUT";
    case Retcode::NoData:
      return "DDS_RETCODE_NO_DATA";
    case Retcode::IllegalOperation:
      return "DDS_RETCODE_ILLEGAL_OPERATION";
    case Retcode::NotAllowedBySecurity:
      return "DDS_RETCODE_NOT_ALLOWED_BY_SECURITY";
    case Retcode::InProgress:
      return "DDS_RETCODE_IN_PROGRESS";
    case Retcode::TryAgain:
      return "DDS_RETCODE_TRY_AGAIN";
    case Retcode::Interrupted:
      return "DDS_RETCODE_INTERRUPTED";
    case Retcode::NotAllowed:
      return "DDS_RETCODE_NOT_ALLOWED";
    case Retcode::HostNotFound:
      return "DDS_RETCODE_HOST_NOT_FOUND";
    case Retcode::NoNetwork:
      return "DDS_RETCODE_NO_NETWORK";
    case Retcode::NoConnection:
      return "DDS_RETCODE_NO_CONNECTION";
    case Retcode::NotEnoughSpace:
      return "DDS_RETCODE_NOT_ENOUGH_SPACE";
    case Retcode::OutOfRange:
      return "DDS_RETCODE_OUT_OF_RANGE";
    case Retcode::NotFound:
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
    case Retcode::Ok:
      throw Error(Retcode::Ok, rc, std::string(what) + " (success thrown as error)");
    case Retcode::Error:
      raise<Retcode::Error>(rc, what);
    case Retcode::Unsupported:
      raise<Retcode::Unsupported>(rc, what);
    case Retcode::BadParameter:
      raise<Retcode::BadParameter>(rc, what);
    case Retcode::PreconditionNotMet:
      raise<Retcode::PreconditionNotMet>(rc, what);
    case Retcode::OutOfResources:
      raise<Retcode::OutOfResources>(rc, what);
    case Retcode::NotEnabled:
      raise<Retcode::NotEnabled>(rc, what);
    case Retcode::ImmutablePolicy:
      raise<Retcode::ImmutablePolicy>(rc, what);
    case Retcode::InconsistentPolicy:
      raise<Retcode::InconsistentPolicy>(rc, what);
    case Retcode::AlreadyDeleted:
      raise<Retcode::AlreadyDeleted>(rc, what);
    case Retcode::Timeout:
      raise<Retcode::Timeout>(rc, what);
    case Retcode::NoData:
      raise<Retcode::NoData>(rc, what);
    case Retcode::IllegalOperation:
      raise<Retcode::IllegalOperation>(rc, what);
    case Retcode::NotAllowedBySecurity:
      raise<Retcode::NotAllowedBySecurity>(rc, what);
    case Retcode::InProgress:
      raise<Retcode::InProgress>(rc, what);
    case Retcode::TryAgain:
      raise<Retcode::TryAgain>(rc, what);
    case Retcode::Interrupted:
      raise<Retcode::Interrupted>(rc, what);
    case Retcode::NotAllowed:
      raise<Retcode::NotAllowed>(rc, what);
    case Retcode::HostNotFound:
      raise<Retcode::HostNotFound>(rc, what);
    case Retcode::NoNetwork:
      raise<Retcode::NoNetwork>(rc, what);
    case Retcode::NoConnection:
      raise<Retcode::NoConnection>(rc, what);
    case Retcode::NotEnoughSpace:
      raise<Retcode::NotEnoughSpace>(rc, what);
    case Retcode::OutOfRange:
      raise<Retcode::OutOfRange>(rc, what);
    case Retcode::NotFound:
      raise<Retcode::NotFound>(rc, what);
  }
  raise<Retcode::Error>(rc, what);
}

}  // namespace fivebar::dds
