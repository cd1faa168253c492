// What every client command of the services shares: the domain, how long to wait for a service.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "fivebar/dds/domain.hpp"

namespace fivebar::cli {

/// Options of every mesh command: which domain, as which identity, how long to wait for a service.
struct MeshOptions {
  std::optional<long> domain;
  std::string security;  ///< --security DIR: a lab identity's directory, empty: CYCLONEDDS_URI
  double wait = 5.0;     ///< for a service to appear [s]
};

/// Adds --domain, --security and --wait.
void add_mesh_options(CLI::App& command, MeshOptions& options);

/// The domain of the options and CYCLONEDDS_URI (or --security's); UsageError when either is bad.
dds::DomainConfig domain_config(const MeshOptions& options);

/// A duration [s] in DDS nanoseconds.
inline dds_duration_t seconds(double value) {
  return static_cast<dds_duration_t>(value * 1e9);
}

}  // namespace fivebar::cli
