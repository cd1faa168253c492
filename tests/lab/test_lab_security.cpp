// A secured mesh across the virtual lab (issue 19): a lab made by `fivebar security init` and
// `add` (each identity's transport is the test's lab template), every service run with its own
// identity by `--security`, the test's participant on pc4 as the operator. It survives what the
// unsecured mesh does: kill -9 and restart of each service, a 3 s cut of the planner's PC. The
// recovery times are printed (LAB-FIGURE), not asserted. Domains 105-109 and 138.
#include <gtest/gtest.h>

#include <future>
#include <stdexcept>
#include <thread>

#include "../unit/control/control_support.hpp"
#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/dds/domain.hpp"
#include "fivebar/wire/execution.hpp"
#include "lab_mesh.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;

namespace fivebar::test::lab {
namespace {

using ExecutionClient = dds::Client<fivebar_ExecutionCommand, fivebar_ExecutionAck>;

/// The DDS Security lab of a test: CAs and governance for the test's domain, and one identity
/// per service and the operator, made by the CLI in the test's directory.
class LabIdentities {
 public:
  explicit LabIdentities(const LabMesh& mesh) : dir_(mesh.dir() / "security") {
    security("init " + dir_.string() + " --lab lab --days 2 --domains " +
             std::to_string(mesh.domain()));
    const std::string base = FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/" + mesh.config().file;
    for (const std::string role : {"envd", "plannerd", "execd", "operator"}) {
      security("add " + dir_.string() + " " + role + " --role " + role + " --days 2 --base " +
               base);
    }
  }
  /// The directory of an identity, as `--security` takes it.
  std::string identity(const std::string& name) const {
    return (dir_ / "identities" / name).string();
  }
  /// A service's arguments: its identity, then args.
  std::vector<std::string> as(const std::string& name, std::vector<std::string> args = {}) const {
    args.insert(args.begin(), {"--security", identity(name)});
    return args;
  }

 private:
  static void security(const std::string& args) {
    const CommandResult made = run_command(std::string(FIVEBAR_CLI) + " security " + args, 60);
    if (made.exit_code != 0)
      throw std::runtime_error("fivebar security " + args + ": " + made.out + made.err);
  }

  std::filesystem::path dir_;
};

/// The test's mesh, secured: the lab's network, its identities, and the test's own participant
/// the operator's (the services' shorthand, `--security`, sets its config the same way).
struct SecuredLab {
  explicit SecuredLab(const LabConfig& config, long domain)
      : mesh(config, domain), identities(mesh) {
    dds::DomainConfig::from_environment(domain, identities.identity("operator"));
  }
  std::unique_ptr<ServiceProcess> ready(const std::string& pc, const std::string& service,
                                        const std::string& log_name,
                                        std::vector<std::string> args = {}) {
    return mesh.ready(pc, "fivebar-" + service, identities.as(service, std::move(args)), log_name);
  }
  std::unique_ptr<ServiceProcess> start(const std::string& pc, const std::string& service,
                                        const std::string& log_name,
                                        std::vector<std::string> args = {}) {
    return mesh.start(pc, "fivebar-" + service, identities.as(service, std::move(args)), log_name);
  }

  LabMesh mesh;
  LabIdentities identities;
};

/// Thesis move 2 straight in joint space; call k aims k * 0.1 mm lower, so each is planned anew.
dds::Sample<fivebar_PlanRequest> move2(int k) {
  auto request = plan_request(ik({-0.150, 0.225}, model::WorkingMode::MinusMinus),
                              {0.150, 0.225 - 1e-4 * k}, fivebar_METHOD_STRAIGHT_LINE);
  request->sample_period = 1e-3;
  return request;
}

/// One plan call that keeps sending (resends when the planners change, attempts of 0.5 s) for up
/// to 30 s: what a client does while a service restarts or its PC is cut off.
dds::CallResult patient_plan(PlanClient& client, int k) {
  auto request = move2(k);
  dds::Sample<fivebar_PlanResponse> response;
  dds::CallResult result = client.call(
      *request, response,
      {.attempt_timeout = DDS_MSECS(500), .attempts = 60, .match_timeout = DDS_SECS(30)});
  if (result.ok() && response->status != fivebar_PLAN_OK) {
    result.status = dds::CallStatus::Timeout;
    result.message = "planner refused: " + std::string(dds::view(response->message));
  }
  return result;
}

/// A motion from kHome (where a fresh execd's simulated robot rests) sent as the operator until
/// accepted (attempts of 0.5 s for up to 30 s); true once it succeeded. accepted_s and done_s:
/// seconds from `since` to the accepting ack and to the success in the status.
bool execute_from_home(ExecutionClient& client, const dds::Participant& participant,
                       Clock::time_point since, double& accepted_s, double& done_s) {
  const DynamicModel dextar(fivebar::model::dextar());
  const Trajectory motion = straight(kHome, kHome + Joints(0.5, 0.5), 150.0, dextar);
  dds::Sample<fivebar_ExecutionCommand> command;
  command->kind = fivebar_COMMAND_EXECUTE;
  wire::points_to_wire(motion.points, command->points);
  dds::Sample<fivebar_ExecutionAck> ack;
  const dds::CallResult sent = client.call(
      *command, ack,
      {.attempt_timeout = DDS_MSECS(500), .attempts = 60, .match_timeout = DDS_SECS(30)});
  accepted_s = seconds_since(since);
  EXPECT_TRUE(sent.ok()) << sent.message;
  if (!sent.ok()) return false;
  EXPECT_TRUE(ack->accepted) << dds::view(ack->reason);
  const std::uint64_t id = command->command_id;
  const bool succeeded = wait_for_status(
      participant,
      [&](const fivebar_ExecutionStatus& s) {
        return s.last_command_id == id && s.last_result == fivebar_RESULT_SUCCEEDED;
      },
      15.0);
  done_s = seconds_since(since);
  return ack->accepted && succeeded;
}

/// Waits up to 30 s until `instance` of `service` is alive and ready in the monitor's view.
bool wait_ready(contract::ServiceMonitor& monitor, const std::string& service,
                const std::string& instance) {
  const auto end = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < end) {
    for (const contract::ServiceView& view : monitor.alive()) {
      if (view.service_name == service && view.instance_id == instance &&
          view.state == fivebar_SERVICE_READY)
        return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

class LabSecurity : public LabTest {};

// envd and plannerd on pc1, execd on pc2, each killed with SIGKILL and started again at once: the
// operator's participant on pc4, alive all along, plans and executes again (a new handshake with
// each restarted service).
TEST_P(LabSecurity, ASecuredMeshPlansAndExecutesAgainAfterKill9AndRestartOfEachService) {
  SecuredLab lab(GetParam(), 105 + GetParam().index);
  auto envd = lab.ready("pc1", "envd", "envd-0", {"--instance-id", "envd-0"});
  auto plannerd = lab.ready("pc1", "plannerd", "plannerd-0");
  auto execd = lab.ready("pc2", "execd", "execd-0");
  const dds::Participant& participant = lab.mesh.participant();
  PlanClient planner(participant, plan_endpoints(), "lab-secure-restart");
  ExecutionClient executor(
      participant, {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}},
      "lab-secure-restart");
  contract::ServiceMonitor monitor(participant);
  const dds::CallResult first = patient_plan(planner, 0);
  ASSERT_TRUE(first.ok()) << first.message << plannerd->log_text();
  double accepted_s = 0.0;
  double done_s = 0.0;
  ASSERT_TRUE(execute_from_home(executor, participant, Clock::now(), accepted_s, done_s))
      << execd->log_text();

  plannerd->kill();
  auto restarted = Clock::now();
  plannerd = lab.start("pc1", "plannerd", "plannerd-1");
  const dds::CallResult replanned = patient_plan(planner, 1);
  const double plannerd_plan_s = seconds_since(restarted);
  EXPECT_TRUE(replanned.ok()) << replanned.message << plannerd->log_text();

  envd->kill();
  restarted = Clock::now();
  envd = lab.start("pc1", "envd", "envd-1", {"--instance-id", "envd-1"});
  EXPECT_TRUE(wait_ready(monitor, "fivebar-envd", "envd-1")) << envd->log_text();
  const double envd_ready_s = seconds_since(restarted);
  const dds::CallResult after_envd = patient_plan(planner, 2);
  const double envd_plan_s = seconds_since(restarted);
  EXPECT_TRUE(after_envd.ok()) << after_envd.message << plannerd->log_text();

  execd->kill();
  restarted = Clock::now();
  execd = lab.start("pc2", "execd", "execd-1");
  EXPECT_TRUE(execute_from_home(executor, participant, restarted, accepted_s, done_s))
      << execd->log_text();
  Figures()
      .add("plannerd_restart_to_plan_s", plannerd_plan_s)
      .add("envd_restart_to_ready_s", envd_ready_s)
      .add("envd_restart_to_plan_s", envd_plan_s)
      .add("execd_restart_to_accepted_s", accepted_s)
      .add("execd_restart_to_succeeded_s", done_s)
      .print(GetParam().name);
}

/// pc1 (envd, plannerd) cut off for `cut_s` (link down): a plan sent by the operator on pc4
/// during the cut is answered once the link is back, and the next one as before.
void plan_through_a_cut(const LabConfig& config, long domain, int cut_s) {
  SecuredLab lab(config, domain);
  auto envd = lab.ready("pc1", "envd", "envd");
  auto plannerd = lab.ready("pc1", "plannerd", "plannerd");
  PlanClient planner(lab.mesh.participant(), plan_endpoints(), "lab-secure-cut");
  auto started = Clock::now();
  ASSERT_TRUE(patient_plan(planner, 0).ok()) << plannerd->log_text();
  const double before_s = seconds_since(started);

  lab.mesh.net().cut("pc1");
  auto during = std::async(std::launch::async, [&] { return patient_plan(planner, 1); });
  std::this_thread::sleep_for(std::chrono::seconds(cut_s));
  lab.mesh.net().reconnect("pc1");
  const auto back = Clock::now();
  const dds::CallResult answered = during.get();
  const double answered_after_s = seconds_since(back);
  EXPECT_TRUE(answered.ok()) << answered.message << plannerd->log_text();
  started = Clock::now();
  const dds::CallResult next = patient_plan(planner, 2);
  const double next_s = seconds_since(started);
  EXPECT_TRUE(next.ok()) << next.message << plannerd->log_text();
  Figures()
      .add("cut_s", cut_s)
      .add("plan_before_s", before_s)
      .add("answered_after_link_back_s", answered_after_s)
      .add("next_plan_s", next_s)
      .print(config.name);
}

TEST_P(LabSecurity, PlansAreAnsweredAgainAfterAThreeSecondCutOfThePlannersPc) {
  plan_through_a_cut(GetParam(), 107 + GetParam().index, 3);
}

// A cut longer than Cyclone's participant lease (10 s): both sides drop the other, and once the
// link is back they rediscover and authenticate anew (where eclipse-cyclonedds/cyclonedds#1895
// saw secure links freeze when only one side's lease had expired).
TEST_P(LabSecurity, PlansAreAnsweredAgainAfterACutLongerThanTheParticipantLease) {
  plan_through_a_cut(GetParam(), GetParam().index == 0 ? 109 : 138, 12);
}

INSTANTIATE_TEST_SUITE_P(Lab, LabSecurity, ::testing::ValuesIn(kLabConfigs), config_name);

}  // namespace
}  // namespace fivebar::test::lab
