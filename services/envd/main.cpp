// fivebar-envd: the environment cache of the mesh (DESIGN.md §1).
#include <numbers>

#include "common/service_options.hpp"
#include "envd/environment_service.hpp"

int main(int argc, char** argv) {
  namespace contract = fivebar::contract;
  namespace dds = fivebar::dds;
  fivebar::service::ShutdownSignal shutdown;
  CLI::App app{"fivebar-envd: robot descriptions, obstacle sets and joint-space maps of the mesh"};
  fivebar::services::CommonOptions common;
  fivebar::envd::EnvironmentOptions options;
  double resolution_deg = 1.0;
  std::string cache_dir;
  std::string state_dir;
  fivebar::services::add_common_options(app, common);
  app.add_option("--robot", options.robots,
                 "built-in robot name or YAML file (repeatable); robot_id = its name")
      ->capture_default_str();
  app.add_option("--resolution-deg", resolution_deg, "joint-space map resolution [deg]")
      ->capture_default_str();
  app.add_option(
      "--state-dir", state_dir,
      "directory of the obstacle sets and versions kept across restarts (default: "
      "$STATE_DIRECTORY/envd, /var/lib/fivebar/envd for root, else ~/.local/state/fivebar/envd; "
      "then domain-N)");
  app.add_option("--cache-dir", cache_dir,
                 "directory of the map cache files (default: STATE_DIR/maps)");
  app.add_option("--threads", options.threads, "map computation threads (0: one per core)");
  return fivebar::services::run_service(
      app, argc, argv, common, "envd", [&](const auto& logger, const auto& participant) {
        options.resolution = resolution_deg * std::numbers::pi / 180.0;
        options.state_dir = state_dir.empty()
                                ? fivebar::envd::default_state_directory(participant.domain_id())
                                : std::filesystem::path(state_dir);
        options.cache_dir =
            cache_dir.empty() ? options.state_dir / "maps" : std::filesystem::path(cache_dir);
        fivebar::envd::EnvironmentService service(participant, options, logger);
        contract::Heartbeat heartbeat(
            participant, common.identity("fivebar-envd", fivebar::kVersion, fivebar::kGitCommit));
        heartbeat.set_state(fivebar_SERVICE_BUSY, "computing maps");
        service.publish_all();
        heartbeat.set_state(fivebar_SERVICE_READY);
        fivebar::service::notify_ready("serving " + std::to_string(service.robot_count()) +
                                       " robots");
        logger->info("ready: instance {}, {} robots", heartbeat.instance_id(),
                     service.robot_count());
        while (!shutdown.stop_requested()) service.serve(DDS_MSECS(100));
        fivebar::service::notify_stopping();
        logger->info("stopping on signal {}", shutdown.signal_number());
        heartbeat.set_state(fivebar_SERVICE_STOPPING);
      });
}
