// fivebar-execd: the executor of one robot, simulated or played back (DESIGN.md §1).
#include <unistd.h>

#include <optional>
#include <sstream>
#include <tuple>

#include "common/service_options.hpp"
#include "execd/execution_service.hpp"
#include "execd/robot_claim_watch.hpp"

namespace {

/// "Q1,Q3" [rad] as joints; UsageError otherwise.
fivebar::kinematics::Joints parse_joints(const std::string& text) {
  std::istringstream in(text);
  double q1 = 0.0;
  double q3 = 0.0;
  char comma = 0;
  if (!(in >> q1 >> comma >> q3) || comma != ',' || !(in >> std::ws).eof()) {
    throw fivebar::dds::UsageError("--initial-joints must be Q1,Q3 [rad], not '" + text + "'");
  }
  return {q1, q3};
}

}  // namespace

int main(int argc, char** argv) {
  namespace contract = fivebar::contract;
  namespace dds = fivebar::dds;
  fivebar::service::ShutdownSignal shutdown;
  CLI::App app{
      "fivebar-execd: runs one robot (a simulated DexTAR or RP-5AH) for the clients of the mesh"};
  fivebar::services::CommonOptions common;
  fivebar::execd::ExecdOptions options;
  auto& plant = options.plant;
  auto& controller = options.executor.controller;
  auto& supervisor = options.executor.supervisor;
  auto& realtime = options.loop.realtime;
  std::string robot_name = "dextar";
  std::string initial;
  // Friction of both motors; not given: the robot description's.
  double viscous = 0.0;
  double coulomb = 0.0;
  double viscous_compensation = 0.0;
  double coulomb_compensation = 0.0;
  const auto friction_option = [&](const std::string& name, double& value,
                                   const std::string& what) {
    return app.add_option(name, value, what + " (default: the robot description's)");
  };
  fivebar::services::add_common_options(app, common);
  app.add_option("--robot", robot_name,
                 "built-in robot name (dextar, rp5ah) or YAML file; robot_id = its name")
      ->capture_default_str();
  app.add_option("--drive", options.drive,
                 "the robot's drives: sim (the simulated plant) or playback:FILE (the joint "
                 "states of the robot in a run log of fivebar-logd, played back; torques go "
                 "nowhere)")
      ->capture_default_str();
  app.add_option("--initial-joints", initial,
                 "Q1,Q3 where the simulated robot starts [rad] (default: tool at "
                 "(0, 0.330) m in -+)");
  // The simulated plant.
  app.add_option("--mass-scale", plant.mass_scale, "plant link masses / model's (mismatch)")
      ->capture_default_str();
  app.add_option("--inertia-scale", plant.inertia_scale, "plant inertias / model's (mismatch)")
      ->capture_default_str();
  const auto* viscous_option = friction_option("--viscous-friction", viscous,
                                               "plant viscous friction of each motor [N m s/rad]");
  const auto* coulomb_option =
      friction_option("--coulomb-friction", coulomb, "plant Coulomb friction of each motor [N m]");
  app.add_option("--encoder-counts", plant.counts_per_turn, "encoder resolution [counts/turn]")
      ->capture_default_str();
  app.add_option("--encoder-bits", plant.counter_bits, "encoder counter width, wraps modulo 2^bits")
      ->capture_default_str();
  app.add_option("--encoder-noise", plant.encoder_noise,
                 "encoder reading noise, standard deviation [counts]")
      ->capture_default_str();
  app.add_option("--drive-torque-limit", plant.torque_limit,
                 "drive saturation [N m] (0: the robot's peak torque)")
      ->capture_default_str();
  app.add_option("--plant-step", plant.step, "plant integration step (RK4) [s]")
      ->capture_default_str();
  app.add_option("--seed", plant.seed, "seed of the sensor noise")->capture_default_str();
  // The controller and the supervisor.
  app.add_option("--pole", controller.pole, "triple pole of the computed-torque PID [1/s]")
      ->capture_default_str();
  const auto* viscous_compensation_option =
      friction_option("--viscous-compensation", viscous_compensation,
                      "viscous friction the controller compensates [N m s/rad]");
  const auto* coulomb_compensation_option =
      friction_option("--coulomb-compensation", coulomb_compensation,
                      "Coulomb friction the controller compensates [N m]");
  app.add_option("--max-tracking-error", supervisor.max_tracking_error,
                 "fault cutoff on |q_d - q| [rad]")
      ->capture_default_str();
  app.add_option("--watchdog", supervisor.watchdog_timeout,
                 "stop an execution when the command thread is silent this long [s] (0: off)")
      ->capture_default_str();
  app.add_option("--start-tolerance", supervisor.start_tolerance,
                 "trajectory start vs robot, modulo 2 pi [rad]")
      ->capture_default_str();
  // The loop.
  app.add_option("--rt-priority", realtime.priority,
                 "SCHED_FIFO priority of the loop (0: plain scheduling)")
      ->capture_default_str();
  app.add_flag("--lock-memory,!--no-lock-memory", realtime.lock_memory,
               "mlockall the process when permitted")
      ->capture_default_str();
  app.add_option("--claim-window", options.claim_window,
                 "at start, look this long for another fivebar-execd of the robot [s]; one serving "
                 "it already: exit status 3")
      ->capture_default_str();
  app.add_option("--monitor-decimation", options.monitor_decimation,
                 "fivebar/joint_state_monitor gets every n-th cycle")
      ->capture_default_str();
  return fivebar::services::run_service(
      app, argc, argv, common, "execd", [&](const auto& logger, const auto& participant) {
        const fivebar::model::RobotModel robot = fivebar::model::resolve_robot(robot_name);
        // The plant has the robot's friction and the controller compensates it, unless told.
        plant.friction = controller.friction = fivebar::dynamics::Friction::of(robot.friction);
        for (const auto& [option, value, coefficients] :
             {std::tuple{viscous_option, viscous, &plant.friction.viscous},
              std::tuple{coulomb_option, coulomb, &plant.friction.coulomb},
              std::tuple{viscous_compensation_option, viscous_compensation,
                         &controller.friction.viscous},
              std::tuple{coulomb_compensation_option, coulomb_compensation,
                         &controller.friction.coulomb}}) {
          if (option->count() > 0) coefficients->setConstant(value);
        }
        if (!initial.empty()) options.initial = parse_joints(initial);
        auto identity = common.identity("fivebar-execd", fivebar::kVersion, fivebar::kGitCommit);
        identity.robot_id = robot.name;
        // STARTING, with the robot: the claim
        contract::Heartbeat heartbeat(participant, identity);
        fivebar::execd::RobotClaimWatch claim(
            participant, {heartbeat.instance_id(), contract::host_name(),
                          static_cast<std::uint32_t>(::getpid()), identity.robot_id, true});
        fivebar::execd::ExecutionService service(participant, robot, options, logger);
        if (const auto settled = claim.settle(std::chrono::duration<double>(options.claim_window));
            !settled.ok()) {
          throw fivebar::service::RefusedToStart(settled.message);
        }
        service.start();
        heartbeat.set_state(fivebar_SERVICE_READY);
        fivebar::service::notify_ready("running robot " + service.robot_id());
        logger->info("ready: instance {}, robot {}", heartbeat.instance_id(), service.robot_id());
        std::pair<fivebar_ServiceState, std::string> reported{fivebar_SERVICE_READY, ""};
        while (!shutdown.wait(std::chrono::milliseconds(50))) {
          const auto shared = claim.check();
          const auto now = shared.ok() ? service.service_state()
                                       : std::pair{fivebar_SERVICE_DEGRADED, shared.message};
          if (now != reported) {
            if (!shared.ok()) logger->error("{}", shared.message);
            reported = now;
            heartbeat.set_state(now.first, now.second);
          }
          heartbeat.set_load(service.load(), 0);
        }
        fivebar::service::notify_stopping();
        logger->info("stopping on signal {}", shutdown.signal_number());
        heartbeat.set_state(fivebar_SERVICE_STOPPING);
        service.stop();
      });
}
