#pragma once

#include <dds/dds.h>

#include <optional>
#include <string>

namespace fivebar::dds {

/// Highest domain id whose RTPS ports fit in 16 bits with the default port mapping.
inline constexpr dds_domainid_t kMaxDomainId = 232;

/// Help of `--security DIR` (every service and the CLI).
inline constexpr const char* kSecurityOptionHelp =
    "run as the lab identity in DIR (DIR/identities/NAME of `fivebar security add`): its "
    "cyclonedds.xml replaces CYCLONEDDS_URI";

/// Where a service or the CLI joins the mesh: domain id (`--domain N`, default 0) and the Cyclone
/// configuration named by CYCLONEDDS_URI (Cyclone reads the variable itself; this makes it visible
/// and checks it before the first participant exists).
struct DomainConfig {
  dds_domainid_t domain_id = 0;
  std::string config_uri;  ///< CYCLONEDDS_URI as set, empty: Cyclone's built-in defaults

  /// Throws UsageError when the domain id is out of [0, 232] or a file:// in the URI does not
  /// exist.
  void validate() const;
  /// One line for logs: "domain 3, CYCLONEDDS_URI=file:///...".
  std::string describe() const;

  /// Domain from the flag (0 when not given) and CYCLONEDDS_URI from the environment; validated.
  /// A security_identity (`--security DIR`) first points CYCLONEDDS_URI at DIR/cyclonedds.xml,
  /// for every participant this process and its children make; UsageError when it has none.
  static DomainConfig from_environment(std::optional<long> domain_flag = std::nullopt,
                                       const std::string& security_identity = {});
};

}  // namespace fivebar::dds
