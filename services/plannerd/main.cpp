// fivebar-plannerd: the planner service of the mesh (DESIGN.md §1).
#include <chrono>

#include "common/service_options.hpp"
#include "fivebar/contract/heartbeat.hpp"
#include "plannerd/planner_service.hpp"

namespace {
/// How often the planner looks whether an envd is alive (the heartbeats' lease is 1 s).
constexpr auto kEnvdCheckPeriod = std::chrono::milliseconds(500);
}  // namespace

int main(int argc, char** argv) {
  namespace contract = fivebar::contract;
  namespace dds = fivebar::dds;
  fivebar::service::ShutdownSignal shutdown;
  CLI::App app{"fivebar-plannerd: plans minimum-time trajectories for the clients of the mesh"};
  fivebar::services::CommonOptions common;
  fivebar::plannerd::PlannerOptions options;
  double settle = 1.0;
  fivebar::services::add_common_options(app, common);
  app.add_option("--robot", options.robots,
                 "built-in robot name or YAML file it may plan for (repeatable)")
      ->capture_default_str();
  app.add_option("--workers", options.workers, "planning threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--queue", options.queue,
                 "requests waiting beyond the busy workers; more get PLAN_BUSY")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option(
         "--idle-spin-us", options.idle_spin_us,
         "how long a worker that finished a plan polls for the next request before it sleeps [us]")
      ->check(CLI::Range(0.0, fivebar::plannerd::PlannerOptions::kMaxIdleSpinUs))
      ->capture_default_str();
  app.add_option("--default-timeout", options.defaults.timeout,
                 "planning time of a request that says 0 [s]")
      ->capture_default_str();
  app.add_option("--max-timeout", options.defaults.max_timeout,
                 "longest planning time a request may ask [s]")
      ->capture_default_str();
  std::size_t reply_cache_mb = options.reply_cache_bytes >> 20;
  app.add_option("--reply-cache-mb", reply_cache_mb,
                 "memory of the replies kept for repeated requests [MB]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--settle", settle,
                 "time to learn the other planners before claiming requests [s]")
      ->capture_default_str();
  return fivebar::services::run_service(
      app, argc, argv, common, "plannerd", [&](const auto& logger, const auto& participant) {
        options.reply_cache_bytes = reply_cache_mb << 20;
        const auto identity =
            common.identity("fivebar-plannerd", fivebar::kVersion, fivebar::kGitCommit);
        fivebar::plannerd::PlannerService service(participant, options, identity.instance_id,
                                                  logger);
        contract::Heartbeat heartbeat(participant, identity);
        contract::ServiceMonitor services(participant);  ///< is an envd alive
        auto envd_checked = std::chrono::steady_clock::time_point{};
        bool envd_alive = true;
        const auto started = std::chrono::steady_clock::now();
        bool ready = false;
        std::string environment_problem;  ///< what the heartbeat says now
        while (!shutdown.stop_requested()) {
          service.serve(DDS_MSECS(50));
          if (!ready && service.has_environment() &&
              std::chrono::steady_clock::now() - started >= std::chrono::duration<double>(settle)) {
            ready = true;
            service.set_ready();
            heartbeat.set_state(fivebar_SERVICE_READY);
            fivebar::service::notify_ready("serving plan requests");
            logger->info("ready: instance {}, {} workers, queue {}", heartbeat.instance_id(),
                         options.workers, options.queue);
          }
          if (const auto now = std::chrono::steady_clock::now();
              now - envd_checked >= kEnvdCheckPeriod) {
            envd_checked = now;
            envd_alive = services.has("fivebar-envd");
          }
          if (ready) {
            std::string problem = service.environment_problem();
            if (problem.empty() && !envd_alive)
              problem = "no fivebar-envd alive: planning on the last maps it published";
            if (problem != environment_problem) {
              heartbeat.set_state(
                  problem.empty() ? fivebar_SERVICE_READY : fivebar_SERVICE_DEGRADED, problem);
              environment_problem = std::move(problem);
            }
          }
          heartbeat.set_load(service.load(), service.queue_depth());
        }
        fivebar::service::notify_stopping();
        logger->info("stopping on signal {}", shutdown.signal_number());
        heartbeat.set_state(fivebar_SERVICE_STOPPING);
        service.stop();
      });
}
