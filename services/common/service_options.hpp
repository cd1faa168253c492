#pragma once

// Options every service takes besides its own: --config, --domain, --security, --log-level,
// --instance-id.

#include <CLI/CLI.hpp>

#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/dds/domain.hpp"
#include "fivebar/dds/error.hpp"
#include "fivebar/model/robot_model.hpp"
#include "fivebar/service/runtime.hpp"
#include "fivebar/service/yaml_config.hpp"
#include "fivebar/version.hpp"

namespace fivebar::services {

struct CommonOptions {
  std::optional<long> domain;  ///< --domain N, default 0
  std::string security;        ///< --security DIR: a lab identity's directory, empty: none
  std::string log_level = "info";
  std::string instance_id;  ///< empty: host-pid

  /// The heartbeat identity of this service.
  contract::ServiceIdentity identity(std::string service_name, std::string version,
                                     std::string git_commit) const {
    return {std::move(service_name),
            instance_id.empty() ? contract::default_instance_id() : instance_id, std::move(version),
            std::move(git_commit), ""};
  }
};

inline void add_common_options(CLI::App& app, CommonOptions& options) {
  service::add_config_option(app);
  app.add_option("--domain", options.domain,
                 "DDS domain id (default 0); CYCLONEDDS_URI selects the config");
  app.add_option("--security", options.security, dds::kSecurityOptionHelp);
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember(service::kLogLevels))
      ->capture_default_str();
  app.add_option("--instance-id", options.instance_id,
                 "instance id in the heartbeat (default host-pid)");
}

using ServiceBody =
    std::function<void(const std::shared_ptr<spdlog::logger>&, const dds::Participant&)>;

/// What every service main does around its own part: parses the command line, makes the logger
/// ("fivebar-" + short_name) and the participant, runs body, and turns errors into the exit
/// status, with a line on stderr: 2 for bad usage (an option, or a file named on the command line:
/// config or robot), 3 for a service refusing to run beside another (service::RefusedToStart), 1
/// for any other failure (services/README.md).
inline int run_service(CLI::App& app, int argc, char** argv, const CommonOptions& common,
                       const std::string& short_name, const ServiceBody& body) {
  const std::string name = "fivebar-" + short_name;
  app.set_version_flag("--version", name + " " + kVersion + " (commit " + kGitCommit + ")");
  const auto report = [&](const std::exception& error, int status) {
    std::cerr << name << ": " << error.what() << "\n";
    return status;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 2;
  }
  try {
    auto logger = service::make_logger(short_name, common.log_level);
    const auto config = dds::DomainConfig::from_environment(common.domain, common.security);
    logger->info("{} {} (commit {}) on {}", name, kVersion, kGitCommit, config.describe());
    std::optional<dds::Participant> participant(std::in_place, config);
    body(logger, *participant);
    service::run_with_deadline([&] { participant.reset(); }, service::kDdsTeardownDeadline, *logger,
                               0);
  } catch (const dds::UsageError& error) {
    return report(error, 2);
  } catch (const model::ModelError& error) {
    return report(error, 2);
  } catch (const service::RefusedToStart& error) {
    return report(error, service::kExitRefusedToStart);
  } catch (const std::exception& error) {
    return report(error, 1);
  }
  return 0;
}

}  // namespace fivebar::services
