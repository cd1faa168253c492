// fivebar-bridge: the mesh's topics live over the Foxglove WebSocket protocol (DESIGN.md §1).
#include <optional>

#include "bridge/bridge_service.hpp"
#include "common/service_options.hpp"

int main(int argc, char** argv) {
  namespace contract = fivebar::contract;
  namespace dds = fivebar::dds;
  fivebar::service::ShutdownSignal shutdown;
  CLI::App app{
      "fivebar-bridge: every topic of the mesh as a Foxglove WebSocket channel (open "
      "ws://HOST:PORT in Foxglove, Lichtblick or PlotJuggler)"};
  fivebar::services::CommonOptions common;
  fivebar::bridge::BridgeOptions options;
  fivebar::services::add_common_options(app, common);
  app.add_option("--bind", options.bind, "address to listen on (0.0.0.0: every interface)")
      ->capture_default_str();
  app.add_option("--port", options.port, "WebSocket port (0: any free one, logged)")
      ->capture_default_str();
  app.add_option("--client-queue-kb", options.client_queue_kb,
                 "bytes waiting for one client before its messages are dropped [KiB]")
      ->capture_default_str();
  options.web_dir = FIVEBAR_WEB_DIR;
  app.add_option("--web-dir", options.web_dir,
                 "the control panel's files, served at http://HOST:PORT/ (empty: no page)")
      ->capture_default_str();
  app.add_flag("--read-only", options.read_only,
               "no actions: the panel and Foxglove clients only watch (no plan, execute, stop...)");
  app.add_option("--robot", options.robots,
                 "robots drawn in fivebar/bridge/robot_2d: built-in name or YAML file "
                 "(repeatable; robot_id = its name)")
      ->capture_default_str();
  return fivebar::services::run_service(
      app, argc, argv, common, "bridge", [&](const auto& logger, const auto& participant) {
        fivebar::bridge::BridgeService service(participant, options, logger);
        const contract::ServiceIdentity identity =
            common.identity("fivebar-bridge", fivebar::kVersion, fivebar::kGitCommit);
        // A person's identity in a secured mesh (viewer, operator) may not write service_status:
        // the bridge then serves without a heartbeat rather than not at all.
        std::optional<contract::Heartbeat> heartbeat;
        try {
          heartbeat.emplace(participant, identity);
          heartbeat->set_state(fivebar_SERVICE_READY);
        } catch (const dds::CodeError<dds::Retcode::NotAllowedBySecurity>& refused) {
          logger->warn(
              "no heartbeat, `fivebar status` does not list this bridge: this identity's role may "
              "not write fivebar/service_status ({})",
              refused.what());
        }
        const std::string address = options.bind + ":" + std::to_string(service.port());
        const std::string url =
            "ws://" + address +
            (options.web_dir.empty() ? "" : " (the panel: http://" + address + "/)");
        fivebar::service::notify_ready("serving " + url);
        logger->info("ready: instance {}, serving {}",
                     heartbeat ? heartbeat->instance_id() : identity.instance_id, url);
        while (!shutdown.stop_requested()) service.serve(std::chrono::milliseconds(100));
        fivebar::service::notify_stopping();
        logger->info("stopping on signal {}: {}", shutdown.signal_number(), service.summary());
        if (heartbeat) heartbeat->set_state(fivebar_SERVICE_STOPPING);
        service.stop();
      });
}
