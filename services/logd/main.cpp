// fivebar-logd: the telemetry logger of the mesh (DESIGN.md §1).
#include <unistd.h>

#include "common/service_options.hpp"
#include "logd/logger_service.hpp"

int main(int argc, char** argv) {
  namespace contract = fivebar::contract;
  namespace dds = fivebar::dds;
  fivebar::service::ShutdownSignal shutdown;
  CLI::App app{"fivebar-logd: records the topics of the mesh into run files (MCAP or SQLite)"};
  fivebar::services::CommonOptions common;
  fivebar::logd::LoggerOptions options;
  std::string directory;
  bool idle = false;
  fivebar::services::add_common_options(app, common);
  app.add_option("--dir", directory, "directory of the run files")->required();
  app.add_option("--topics", options.topics, "topics to record (default: every fivebar topic)");
  app.add_option("--split-size", options.split_size_mb,
                 "start a new file past this size [MB] (0: never)")
      ->capture_default_str();
  app.add_option("--split-duration", options.split_duration,
                 "start a new file after this long [s] (0: never)")
      ->capture_default_str();
  app.add_option("--batch-ms", options.batch_ms,
                 "commit window [ms]: a crash loses at most this much")
      ->capture_default_str();
  app.add_option("--format", options.format,
                 "format of the run files: mcap (zstd chunks, indexed) or sqlite (rosbag2-like); "
                 "a file named by a start or split command ending in .mcap or .db3 is in that "
                 "format")
      ->capture_default_str();
  app.add_flag("--idle", idle, "wait for a start command instead of recording at once");
  return fivebar::services::run_service(
      app, argc, argv, common, "logd", [&](const auto& logger, const auto& participant) {
        options.directory = directory;
        options.start_recording = !idle;
        const auto identity =
            common.identity("fivebar-logd", fivebar::kVersion, fivebar::kGitCommit);
        char host[256] = {};
        ::gethostname(host, sizeof host - 1);
        const fivebar::recorder::Metadata metadata{
            {std::string(fivebar::recorder::keys::kRecorder),
             "fivebar-logd " + std::string(fivebar::kVersion) + " (commit " + fivebar::kGitCommit +
                 ")"},
            {std::string(fivebar::recorder::keys::kHost), host}};
        fivebar::logd::LoggerService service(participant, options, identity.instance_id, metadata,
                                             logger);
        contract::Heartbeat heartbeat(participant, identity);
        std::string reported = "?";
        const auto report = [&] {
          std::string problem = service.problem();
          if (problem == reported) return;
          reported = problem;
          heartbeat.set_state(service.state() == fivebar_LOGGER_FAULT ? fivebar_SERVICE_FAULT
                              : problem.empty()                       ? fivebar_SERVICE_READY
                                                                      : fivebar_SERVICE_DEGRADED,
                              problem);
        };
        report();
        const std::string file = service.current_file();
        fivebar::service::notify_ready(file.empty() ? "idle" : "recording to " + file);
        logger->info("ready: instance {}, {}", heartbeat.instance_id(),
                     file.empty() ? "idle" : "recording to " + file);
        while (!shutdown.stop_requested()) {
          service.serve(std::chrono::milliseconds(100));
          report();
        }
        fivebar::service::notify_stopping();
        logger->info("stopping on signal {}", shutdown.signal_number());
        heartbeat.set_state(fivebar_SERVICE_STOPPING);
        service.stop();
      });
}
