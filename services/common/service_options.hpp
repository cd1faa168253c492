#pragma once

// Options every service takes besides its own: --config, --domain, --log-level, --instance-id.

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "fivebar/dds/heartbeat.hpp"
#include "fivebar/service/yaml_config.hpp"

namespace fivebar::services {

struct CommonOptions {
  std::optional<long> domain;  ///< --domain N, default 0
  std::string log_level = "info";
  std::string instance_id;     ///< empty: host-pid

  /// The heartbeat identity of this service.
  dds::ServiceIdentity identity(std::string service_name, std::string version, std::string git_commit) const {
    return {std::move(service_name), instance_id.empty() ? dds::default_instance_id() : instance_id,
            std::move(version), std::move(git_commit), ""};
  }
};

inline void add_common_options(CLI::App& app, CommonOptions& options) {
  service::add_config_option(app);
  app.add_option("--domain", options.domain, "DDS domain id (default 0); CYCLONEDDS_URI selects the config");
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error or off")->capture_default_str();
  app.add_option("--instance-id", options.instance_id, "instance id in the heartbeat (default host-pid)");
}

}  // namespace fivebar::services
