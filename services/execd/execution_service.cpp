#include "execd/execution_service.hpp"

#include <cmath>
#include <future>
#include <numbers>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/dds/error.hpp"
#include "fivebar/drives/recorded_run.hpp"
#include "fivebar/drives/simulated_drive.hpp"
#include "fivebar/topics.h"
#include "fivebar/trajectory/limits.hpp"
#include "fivebar/wire/execution.hpp"
#include "fivebar/wire/plan.hpp"

namespace fivebar::execd {
namespace {

using Clock = std::chrono::steady_clock;
using control::SupervisorState;
using execution::CommandKey;

/// Converts the invalid arguments of a library's validation into the usage errors of a service
/// option (its model::ModelError already is one to run_service).
template <class Body>
auto as_usage(Body body) {
  try {
    return body();
  } catch (const dds::UsageError&) {
    throw;
  } catch (const std::invalid_argument& error) {
    throw dds::UsageError(error.what());
  }
}

CommandKey key_of(const fivebar_ExecutionCommand& command) {
  return CommandKey::make(dds::view(command.client_id), command.command_id);
}

constexpr std::string_view kPlayback = "playback:";
/// How long start() waits for the loop's first report [s].
constexpr std::chrono::seconds kFirstReportTimeout{10};

/// The drive --drive names: the simulated plant, or the playback of the robot's joint states in a
/// run log (its encoders those of the plant options). Throws dds::UsageError when the log cannot
/// be played back.
std::unique_ptr<drives::Drive> make_drive(const ExecdOptions& options,
                                          const model::RobotModel& robot) {
  if (options.drive == "sim") {
    return std::make_unique<drives::SimulatedDrive>(
        robot, options.plant, options.initial.value_or(execution::default_home(robot)));
  }
  try {
    const recorder::LogReader log(options.drive.substr(kPlayback.size()));
    return std::make_unique<drives::PlaybackDrive>(drives::read_recorded_run(log, robot.name),
                                                   drives::encoders_of(options.plant));
  } catch (const std::exception& error) {
    throw dds::UsageError("--drive " + options.drive + ": " + error.what());
  }
}

}  // namespace

void ExecdOptions::validate() const {
  if (drive != "sim" && !(drive.starts_with(kPlayback) && drive.size() > kPlayback.size())) {
    throw dds::UsageError("--drive must be sim or playback:FILE, not '" + drive + "'");
  }
  plant.validate();
  if (initial && !initial->allFinite()) {
    throw dds::UsageError("--initial-joints must be finite");
  }
  as_usage([&] {
    executor.validate();
    loop.validate();
  });
  if (monitor_decimation == 0) throw dds::UsageError("--monitor-decimation must be at least 1");
  if (!(std::isfinite(status_period) && status_period > 0.0 && status_period <= 10.0)) {
    throw dds::UsageError("the status period must be in (0, 10] s");
  }
  if (!(std::isfinite(preempt_timeout) && preempt_timeout > 0.0)) {
    throw dds::UsageError("the preempt timeout must be positive");
  }
  if (!(std::isfinite(claim_window) && claim_window >= 0.0 && claim_window <= 60.0)) {
    throw dds::UsageError("--claim-window must be in [0, 60] s");
  }
}

ExecutionService::ExecutionService(const dds::Participant& participant, model::RobotModel robot,
                                   ExecdOptions options, std::shared_ptr<spdlog::logger> logger)
    : options_((options.validate(), std::move(options))),
      logger_(std::move(logger)),
      robot_(std::move(robot)),
      robot_id_(robot_.name),
      five_bar_(robot_),
      drive_(make_drive(options_, robot_)),
      executor_(as_usage([&] { return execution::Executor(robot_, options_.executor, *drive_); })),
      loop_(executor_, options_.loop),
      server_(participant,
              {fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_EXECUTION_ACK, {}}),
      command_writers_(participant, *contract::find_topic(fivebar_topic_names_EXECUTION_COMMAND)),
      status_topic_(participant, fivebar_topic_names_EXECUTION_STATUS),
      joint_topic_(participant, fivebar_topic_names_JOINT_STATE),
      monitor_topic_(participant, fivebar_topic_names_JOINT_STATE_MONITOR),
      status_writer_(participant, status_topic_, dds::writer_qos(dds::Profile::State)),
      joint_writer_(participant, joint_topic_, dds::writer_qos(dds::Profile::State)),
      monitor_writer_(participant, monitor_topic_, dds::writer_qos(dds::Profile::Telemetry)),
      control_(robot_id_) {
  fivebar_JointState probe{};
  dds::assign_string(probe.robot_id, robot_id_, "robot name");
}

ExecutionService::~ExecutionService() {
  stop();
}

void ExecutionService::start() {
  if (started_) return;
  started_ = true;
  std::promise<void> running;
  std::future<void> ready = running.get_future();
  loop_thread_ = std::thread([this, &running] {
    loop_.run([&](const execution::RealtimeReport& granted) {
      logger_->info("control loop at {:.0f} Hz: {}", 1.0 / executor_.period(), granted.describe());
      running.set_value();
    });
    loop_finished_ = true;
  });
  ready.wait();
  publisher_thread_ = std::thread([this] { publish(); });
  {
    // Commands are taken once the robot's position is known: a command resent to a restarted
    // execd, already in its reader, is decided from where the robot is.
    std::unique_lock lock(latest_mutex_);
    if (!position_known_.wait_for(lock, kFirstReportTimeout, [this] { return latest_.known; })) {
      lock.unlock();
      loop_.request_stop();
      loop_thread_.join();
      publisher_thread_.join();
      started_ = false;
      throw std::runtime_error("the control loop reported no position within " +
                               std::to_string(kFirstReportTimeout.count()) + " s");
    }
  }
  worker_thread_ = std::thread([this] { work(); });
  commands_thread_ = std::thread([this] { read_commands(); });
}

void ExecutionService::stop() {
  if (!started_) return;
  started_ = false;
  loop_.request_stop();
  loop_thread_.join();
  publisher_thread_.join();
  stopping_ = true;
  server_.wake();
  jobs_ready_.notify_all();
  commands_thread_.join();
  worker_thread_.join();
  logger_->info("drives off; control loop stopped after {} cycles ({} overruns)",
                loop_.timing().cycles, loop_.timing().overruns);
}

std::pair<fivebar_ServiceState, std::string> ExecutionService::service_state() const {
  const Latest now = latest();
  switch (now.state) {
    case SupervisorState::Executing:
      return {fivebar_SERVICE_BUSY, {}};
    case SupervisorState::Fault:
      return {fivebar_SERVICE_FAULT, now.message.empty() ? "fault: send reset" : now.message};
    case SupervisorState::Estop:
      return {fivebar_SERVICE_DEGRADED, "emergency stop: send reset to resume"};
    case SupervisorState::Holding:
      // After a run: at rest but powered, which `fivebar status` and the panel must not hide.
      return {fivebar_SERVICE_READY, "HOLDING its last position, drives on (reset: IDLE)"};
    case SupervisorState::Idle:
      break;
  }
  return {fivebar_SERVICE_READY, {}};
}

double ExecutionService::load() const {
  return latest().load;
}

ExecutionService::Latest ExecutionService::latest() const {
  std::scoped_lock lock(latest_mutex_);
  return latest_;
}

bool ExecutionService::for_this_robot(const fivebar_ExecutionCommand& command) const {
  const std::string_view target = dds::view(command.robot_id);
  return target.empty() || target == robot_id_;
}

// ------------------------------------------------------------------ commands thread

void ExecutionService::read_commands() {
  CommandKey loop_end_asked;
  while (!stopping_) {
    loop_.feed_watchdog();
    server_.take_new(
        [this](dds::Sample<fivebar_ExecutionCommand>&& command) { accept(std::move(command)); },
        DDS_MSECS(20),
        [this](const fivebar_ExecutionCommand& command) { return for_this_robot(command); });
    end_loop_of_a_lost_client(loop_end_asked);
    release_a_lost_holder();
  }
}

void ExecutionService::end_loop_of_a_lost_client(CommandKey& asked) {
  command_writers_.take();
  const Latest now = latest();
  if (!now.active_repeats || now.active == asked ||
      command_writers_.liveliness(now.active.client_id(), now.active.id) !=
          dds::WriterLiveliness::Lost) {
    return;
  }
  if (!loop_.submit_command({execution::CommandKind::EndLoop, now.active, false, true, -1}))
    return;  // next time
  asked = now.active;
  logger_->info(
      "command {} of {}: its client is lost (liveliness): the loop ends at the end of its pass",
      now.active.id, now.active.client_id());
}

template <class Change>
decltype(auto) ExecutionService::change_control(Change&& change) {
  std::scoped_lock lock(control_mutex_);
  const std::uint64_t before = control_.changes();
  const auto noted = [&] {
    if (control_.changes() == before) return;
    logger_->info("control of {}: {}", robot_id_, control_.last_change());
    control_changes_ = control_.changes();
  };
  if constexpr (std::is_void_v<decltype(change(control_))>) {
    change(control_);
    noted();
  } else {
    auto result = change(control_);
    noted();
    return result;
  }
}

void ExecutionService::release_a_lost_holder() {
  change_control([this](execution::ControlOwnership& control) {
    const execution::ControlHolder& holder = control.holder();
    if (!holder.held()) return;
    if (!(holder.lease == lease_)) {
      lease_ = holder.lease;
      lease_writer_ = 0;
    }
    if (lease_writer_ == 0)
      lease_writer_ = command_writers_.writer_of(lease_.client_id(), lease_.id);
    if (command_writers_.liveliness(lease_writer_) == dds::WriterLiveliness::Lost)
      control.lease_lost();
  });
}

void ExecutionService::control_into(fivebar_ExecutionStatus& status) const {
  std::scoped_lock lock(control_mutex_);
  wire::control_to_wire(control_.holder(), status.control);
  status.control_changes = control_.changes();
  static_cast<void>(dds::set_string(
      status.control_change, control_.last_change().substr(0, sizeof status.control_change - 1)));
}

std::optional<ExecutionService::Answer> ExecutionService::decide_control(
    const fivebar_ExecutionCommand& command) {
  if (command.kind == fivebar_COMMAND_ESTOP) return std::nullopt;  // from anyone, always
  const CommandKey key = key_of(command);
  const std::string_view host = dds::view(command.host);
  const execution::ControlDecision decision =
      change_control([&](execution::ControlOwnership& control) {
        if (command.kind == fivebar_COMMAND_TAKE_CONTROL)
          return control.take(key, host, execution::WallClock::now());
        if (command.kind == fivebar_COMMAND_RELEASE_CONTROL)
          return control.release(key.client_id());
        execution::ControlDecision may = control.may_command(key.client_id());
        if (may.ok() && command.kind == fivebar_COMMAND_EXECUTE)
          control.executing(key, host, command.keep_control, execution::WallClock::now());
        return may;
      });
  const bool control_command = command.kind == fivebar_COMMAND_TAKE_CONTROL ||
                               command.kind == fivebar_COMMAND_RELEASE_CONTROL;
  if (decision.ok() && !control_command) return std::nullopt;
  return Answer{decision.ok(), decision.refusal, !decision.ok()};
}

void ExecutionService::accept(dds::Sample<fivebar_ExecutionCommand>&& command) {
  Job job;
  job.answer = decide_control(*command);
  const auto kind = wire::command_kind_from_wire(command->kind);
  if (!job.answer) {
    if (!kind) {
      job.answer =
          Answer{false, "unknown command kind " + std::to_string(static_cast<int>(command->kind))};
    } else if (*kind != execution::CommandKind::Execute) {
      if (loop_.submit_command({*kind, key_of(*command)})) return;  // the loop answers
      job.answer = Answer{false, execution::Verdict{.cause = execution::Cause::NoBuffer}.message()};
    } else if (std::string problem = trajectory::count_problem(command->points._length);
               !problem.empty()) {
      job.answer = Answer{false, std::move(problem)};  // before the points are copied
    }
  }
  job.command = std::move(command);
  {
    std::scoped_lock lock(jobs_mutex_);
    jobs_.push_back(std::move(job));
  }
  jobs_ready_.notify_one();
}

// ------------------------------------------------------------------ worker thread

void ExecutionService::work() {
  while (!stopping_) {
    std::optional<Job> job;
    {
      std::unique_lock lock(jobs_mutex_);
      jobs_ready_.wait_for(lock, std::chrono::milliseconds(2),
                           [&] { return stopping_ || !jobs_.empty(); });
      if (!jobs_.empty()) {
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
    }
    answer_acks();
    if (!job) continue;
    const fivebar_ExecutionCommand& command = *job->command;
    if (job->answer) {
      reply(key_of(command), *job->answer);
    } else {
      execute(command);
    }
  }
}

void ExecutionService::execute(const fivebar_ExecutionCommand& command) {
  const CommandKey key = key_of(command);
  const auto reject = [&](const std::string& reason) { reply(key, {false, reason}); };
  Latest now = latest();  // known: the worker starts after the loop's first report
  if (now.state == SupervisorState::Executing) {
    if (!command.preempt) {
      return reject(
          execution::Verdict{.cause = execution::Cause::Busy, .by = now.active}.message());
    }
    if (!preempt(key)) {
      return reject("preempt: the running execution did not come to rest within " +
                    std::to_string(options_.preempt_timeout) + " s");
    }
    now = latest();
  }
  const std::optional<int> slot = loop_.acquire_slot();
  if (!slot) return reject(execution::Verdict{.cause = execution::Cause::NoBuffer}.message());
  trajectory::Trajectory candidate;
  candidate.points = wire::points_from_wire(command.points);
  const control::CheckResult check =
      executor_.prepare(std::move(candidate), now.q, command.repeat, loop_.slot(*slot));
  if (!check.ok()) {
    loop_.release_slot(*slot);
    return reject(check.message());
  }
  if (!loop_.submit_execute(
          {execution::CommandKind::Execute, key, command.preempt, false, *slot})) {
    loop_.release_slot(*slot);
    return reject(execution::Verdict{.cause = execution::Cause::NoBuffer}.message());
  }
  // The loop starts it (or refuses it) and its ack is answered by answer_acks().
}

bool ExecutionService::preempt(const CommandKey& key) {
  const std::uint64_t asked_at = latest().sequence;
  if (!loop_.submit_execute({execution::CommandKind::Stop, key, true, true, -1})) return false;
  const auto deadline = Clock::now() + std::chrono::duration<double>(options_.preempt_timeout);
  while (Clock::now() < deadline) {
    const Latest now = latest();
    if (now.sequence > asked_at && now.state != SupervisorState::Executing) return true;
    answer_acks();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

void ExecutionService::answer_acks() {
  execution::Ack ack;
  while (loop_.take_ack(ack)) {
    if (ack.internal) continue;
    reply(ack.key, {ack.accepted, ack.accepted ? std::string() : ack.verdict.message()});
  }
}

void ExecutionService::run_over(const CommandKey& key) {
  change_control([&](execution::ControlOwnership& control) { control.run_over(key); });
}

void ExecutionService::reply(const CommandKey& key, const Answer& answer) {
  if (!answer.accepted) run_over(key);  // an execute refused: a control held for it ends
  dds::Sample<fivebar_ExecutionAck> ack;
  static_cast<void>(dds::set_string(ack->client_id, key.client_id()));
  ack->command_id = key.id;
  static_cast<void>(dds::set_string(ack->robot_id, robot_id_));
  ack->accepted = answer.accepted;
  static_cast<void>(dds::set_string(ack->reason, answer.reason.substr(0, sizeof ack->reason - 1)));
  ack->refused_by_control = answer.refused_by_control;
  {
    std::scoped_lock lock(control_mutex_);
    wire::control_to_wire(control_.holder(), ack->control);
  }
  if (answer.accepted) {
    logger_->info("command {} of {}: accepted", key.id, key.client_id());
  } else {
    logger_->info("command {} of {}: rejected: {}", key.id, key.client_id(), answer.reason);
  }
  try {
    server_.reply(std::move(ack));
  } catch (const std::exception& error) {
    logger_->error("ack of command {} of {} not sent: {}", key.id, key.client_id(), error.what());
  }
}

// ------------------------------------------------------------------ publisher thread

void ExecutionService::publish() {
  execution::CycleReport report;
  fivebar_JointState joint{};
  static_cast<void>(dds::set_string(joint.robot_id, robot_id_));
  dds::Sample<fivebar_ExecutionStatus> status;
  static_cast<void>(dds::set_string(status->robot_id, robot_id_));
  std::uint64_t published_changes = ~std::uint64_t{0};
  std::uint64_t published_control = 0;  ///< control changes in the last status written
  double status_stamp = -1e9;
  execution::ExecutionRecord logged_start;
  execution::ExecutionRecord logged_end;
  for (;;) {
    const bool finished = loop_finished_.load();
    bool any = false;
    while (loop_.take_report(report)) {
      any = true;
      wire::joint_state_to_wire(report, joint);
      joint.working_mode = wire::mode_to_wire(five_bar_.working_mode(report.step.q));
      static_cast<void>(joint_writer_.write(joint));
      if (report.sequence % options_.monitor_decimation == 0)
        static_cast<void>(monitor_writer_.write(joint));
      const std::uint64_t control_changes = control_changes_.load();
      if (report.changes == published_changes && control_changes == published_control &&
          report.stamp - status_stamp < options_.status_period) {
        std::scoped_lock lock(latest_mutex_);
        latest_.q = report.step.q;
        latest_.sequence = report.sequence;
        continue;
      }
      const auto same = [](const execution::ExecutionRecord& a,
                           const execution::ExecutionRecord& b) {
        return a.key == b.key && a.started == b.started;
      };
      if (report.active && !same(report.current, logged_start)) {
        logged_start = report.current;
        logger_->info("command {} of {}: executing {:.3f} s{}", logged_start.key.id,
                      logged_start.key.client_id(), logged_start.duration,
                      logged_start.repeat ? ", repeated" : "");
      }
      const execution::ExecutionRecord& last = report.last;
      const bool ended = last.outcome != execution::Outcome::None && !same(last, logged_end);
      if (ended) {
        logged_end = last;
        logger_->info(
            "command {} of {}: {} after {:.3f} s, max tracking error {:.5f} {:.5f} deg: {}",
            last.key.id, last.key.client_id(), execution::to_string(last.outcome), last.elapsed,
            last.max_error[0] * 180.0 / std::numbers::pi,
            last.max_error[1] * 180.0 / std::numbers::pi, last.verdict.message());
        run_over(last.key);  // the status of its end shows the robot free
      }
      wire::status_to_wire(report, *status);
      control_into(*status);
      static_cast<void>(status_writer_.write(*status));
      published_changes = report.changes;
      published_control = status->control_changes;
      status_stamp = report.stamp;
      std::unique_lock lock(latest_mutex_);
      if (!latest_.known) {
        latest_.known = true;
        position_known_.notify_all();
      }
      latest_.q = report.step.q;
      latest_.state = report.step.state;
      latest_.sequence = report.sequence;
      latest_.active = report.active ? report.current.key : CommandKey{};
      latest_.active_repeats = report.active && report.current.repeat;
      latest_.load = report.timing.compute_p50 / report.timing.period;
      if (ended)
        latest_.message =
            last.outcome == execution::Outcome::Succeeded ? "" : last.verdict.message();
    }
    if (finished && !any) return;
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace fivebar::execd
