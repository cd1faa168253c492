#pragma once

#include <string>
#include <vector>

#include "fivebar/dds/error.hpp"

namespace fivebar::cli {

/// True when DDS Security refused what failed: an entity its permissions do not grant
/// (DDS_RETCODE_NOT_ALLOWED_BY_SECURITY), or the participant of a config with a `<Security>`
/// section (Cyclone 0.10 returns DDS_RETCODE_ERROR when its own certificate, permissions or
/// governance do not verify, and prints the reason on stderr).
bool refused_by_security(const dds::Error& error);

/// The names `fivebar security init --protection` takes, the default first.
std::vector<std::string> governance_protections();

}  // namespace fivebar::cli
