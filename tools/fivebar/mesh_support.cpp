#include "fivebar/mesh_support.hpp"

#include "fivebar/cli_support.hpp"
#include "fivebar/dds/error.hpp"

namespace fivebar::cli {

void add_mesh_options(CLI::App& command, MeshOptions& options) {
  command.add_option("--domain", options.domain,
                     "DDS domain id (default 0); CYCLONEDDS_URI selects the config");
  command.add_option("--security", options.security, dds::kSecurityOptionHelp);
  command.add_option("--wait", options.wait, "how long to wait for the service to appear [s]")
      ->capture_default_str();
}

dds::DomainConfig domain_config(const MeshOptions& options) {
  if (!(options.wait > 0.0 && options.wait < 3600.0))
    throw UsageError("--wait must be in (0, 3600) s");
  try {
    return dds::DomainConfig::from_environment(options.domain, options.security);
  } catch (const dds::UsageError& error) {
    throw UsageError(error.what());
  }
}

}  // namespace fivebar::cli
