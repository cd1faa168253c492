// fivebar: the reference client of the fivebar mesh.
#include <iostream>
#include <string>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
#include "fivebar/dds/error.hpp"
#include "fivebar/security_commands.hpp"
#include "fivebar/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fivebar: plan, execute and inspect motions of planar five-bar robots"};
  app.set_version_flag("--version", std::string("fivebar ") + fivebar::kVersion + " (commit " +
                                        fivebar::kGitCommit + ")");
  app.require_subcommand(1);
  fivebar::cli::register_kinematics_commands(app);
  fivebar::cli::register_dynamics_command(app);
  fivebar::cli::register_bench_command(app);
  fivebar::cli::register_workspace_commands(app);
  fivebar::cli::register_mesh_commands(app);
  fivebar::cli::register_execution_commands(app);
  fivebar::cli::register_log_commands(app);
  fivebar::cli::register_security_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForAllHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForVersion& version) {
    return app.exit(version);
  } catch (const CLI::ParseError& error) {
    app.exit(error);
    return 2;
  } catch (const fivebar::cli::UsageError& error) {
    std::cerr << "fivebar: " << error.what() << "\n";
    return 2;
  } catch (const fivebar::cli::ControlRefused& refused) {
    if (*refused.what() != '\0') std::cerr << "fivebar " << refused.what() << "\n";
    return 3;
  } catch (const fivebar::cli::CommandFailed& failed) {
    if (*failed.what() != '\0') std::cerr << "fivebar " << failed.what() << "\n";
    return 1;
  } catch (const fivebar::dds::Error& error) {
    if (!fivebar::cli::refused_by_security(error)) {
      std::cerr << "fivebar: internal error: " << error.what() << "\n";
      return 1;
    }
    std::cerr
        << "fivebar: not allowed by DDS Security: " << error.what()
        << "\n  (the permissions of the identity in CYCLONEDDS_URI do not grant this, or its own "
           "certificate, permissions or governance did not verify)\n";
    return 1;
  } catch (const std::exception& error) {
    std::cerr << "fivebar: internal error: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
