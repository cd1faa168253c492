#pragma once

#include <CLI/CLI.hpp>

namespace fivebar::cli {

/// `fivebar ik` and `fivebar dk`.
void register_kinematics_commands(CLI::App& app);
/// `fivebar dynamics`.
void register_dynamics_command(CLI::App& app);
/// `fivebar bench SUITE`.
void register_bench_command(CLI::App& app);
/// `fivebar workspace` and `fivebar path`.
void register_workspace_commands(CLI::App& app);
/// `fivebar plan`, `fivebar obstacles` and `fivebar status`: clients of the services.
void register_mesh_commands(CLI::App& app);
/// `fivebar execute`, `stop`, `hold`, `reset`, `estop` and `monitor`: clients of fivebar-execd.
void register_execution_commands(CLI::App& app);
/// `fivebar log info|export|plot|start|stop|split` and `fivebar replay`: run logs of fivebar-logd.
void register_log_commands(CLI::App& app);
/// `fivebar security init|add|show|revoke`: DDS Security material of a lab.
void register_security_commands(CLI::App& app);

}  // namespace fivebar::cli
