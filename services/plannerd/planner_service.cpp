#include "plannerd/planner_service.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "fivebar/dds/error.hpp"
#include "fivebar/planning/planner.hpp"
#include "fivebar/topics.h"
#include "fivebar/wire/environment.hpp"
#include "fivebar/wire/hash.hpp"

namespace fivebar::plannerd {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kClaimRefresh = std::chrono::milliseconds(100);
constexpr std::string_view kServiceName = "fivebar-plannerd";

/// A planner in this state answers requests, so it counts in the claim rule (idl/README.md).
bool serving(fivebar_ServiceState state) {
  return state == fivebar_SERVICE_READY || state == fivebar_SERVICE_BUSY ||
         state == fivebar_SERVICE_DEGRADED;
}

void set_message(fivebar_PlanResponse& response, fivebar_PlanStatus status,
                 const std::string& message) {
  response.status = status;
  static_cast<void>(
      dds::set_string(response.message, message.substr(0, sizeof response.message - 1)));
}

}  // namespace

void PlannerOptions::validate() const {
  if (workers == 0) throw dds::UsageError("--workers must be at least 1");
  if (queue == 0) throw dds::UsageError("--queue must be at least 1");
  if (versions_kept == 0) throw dds::UsageError("at least one environment version must be kept");
  if (!(idle_spin_us >= 0.0 && idle_spin_us <= kMaxIdleSpinUs))
    throw dds::UsageError("--idle-spin-us must be between 0 and " +
                          std::to_string(static_cast<int>(kMaxIdleSpinUs)));
}

PlannerService::PlannerService(const dds::Participant& participant, PlannerOptions options,
                               std::string instance_id, std::shared_ptr<spdlog::logger> logger)
    : options_((options.validate(), std::move(options))),
      instance_id_(std::move(instance_id)),
      logger_(std::move(logger)),
      server_(participant,
              {fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}},
              {.cache_bytes = options_.reply_cache_bytes}),
      monitor_(participant),
      map_topic_(participant, fivebar_topic_names_JOINT_SPACE_MAP),
      obstacle_topic_(participant, fivebar_topic_names_OBSTACLE_SET),
      map_reader_(participant, map_topic_, dds::reader_qos(dds::Profile::Durable)),
      obstacle_reader_(participant, obstacle_topic_, dds::reader_qos(dds::Profile::Durable)),
      joint_topic_(participant, fivebar_topic_names_JOINT_STATE_MONITOR),
      joint_reader_(participant, joint_topic_, dds::reader_qos(dds::Profile::Telemetry)) {
  for (const std::string& name : options_.robots) {
    auto robot = std::make_shared<const model::RobotModel>(model::resolve_robot(name));
    models_[robot->name] = robot;
  }
  watcher_ = std::thread([this] { watch_environment(); });
  for (unsigned i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { work(); });
}

void PlannerService::set_ready() {
  // The untargeted requests that came while this planner settled were claimed by the planners
  // that serve already, if any (it was not one of them): it answers those only when alone.
  bool alone = true;
  for (const contract::ServiceView& view : monitor_.alive()) {
    alone &= !(view.service_name == kServiceName && view.instance_id != instance_id_ &&
               serving(view.state));
  }
  server_.take_new(
      [this](dds::Sample<fivebar_PlanRequest>&& request) { accept(std::move(request)); }, 0,
      [&](const fivebar_PlanRequest& request) {
        const std::string_view target = dds::view(request.planner_id);
        return target.empty() ? alone : target == instance_id_;
      });
  server_.listen([this](dds::Sample<fivebar_PlanRequest>&& request) { accept(std::move(request)); },
                 [this](const fivebar_PlanRequest& request) { return claims(request); },
                 [this](const std::string& what) { logger_->error("{}", what); });
}

PlannerService::~PlannerService() {
  stop();
}

void PlannerService::stop() {
  if (stop_.exchange(true)) return;
  server_.stop_listening();
  queue_ready_.notify_all();
  map_reader_.wake();
  server_.wake();
  if (watcher_.joinable()) watcher_.join();
  for (std::thread& worker : workers_) worker.join();
}

bool PlannerService::has_environment() const {
  std::scoped_lock lock(environment_mutex_);
  return !environments_.empty();
}

std::string PlannerService::environment_problem() const {
  std::scoped_lock lock(environment_mutex_);
  std::string problems;
  for (const auto& [robot_id, problem] : environment_problems_)
    problems += (problems.empty() ? "" : "; ") + problem;
  return problems;
}

double PlannerService::load() const {
  std::scoped_lock lock(queue_mutex_);
  return static_cast<double>(busy_) / options_.workers;
}

std::uint32_t PlannerService::queue_depth() const {
  std::scoped_lock lock(queue_mutex_);
  return static_cast<std::uint32_t>(queue_.size());
}

void PlannerService::serve(dds_duration_t timeout) {
  server_.send_deferred(timeout);
}

bool PlannerService::claims(const fivebar_PlanRequest& request) {
  const std::string_view target = dds::view(request.planner_id);
  if (!target.empty()) return target == instance_id_;
  const auto now = Clock::now();
  if (now - claim_checked_ > kClaimRefresh) {
    claim_checked_ = now;
    claim_owner_ = instance_id_;
    for (const contract::ServiceView& view : monitor_.alive()) {
      if (view.service_name == kServiceName && serving(view.state) &&
          view.instance_id < claim_owner_) {
        claim_owner_ = view.instance_id;
      }
    }
  }
  return claim_owner_ == instance_id_;
}

void PlannerService::accept(dds::Sample<fivebar_PlanRequest>&& request) {
  Job job;
  job.received = Clock::now();
  fivebar_PlanResponse& response = *job.response;
  dds::copy_key(*request, response);
  static_cast<void>(dds::set_string(response.planner_id, instance_id_));
  bool valid = false;
  try {
    valid = check_request(*request, response, job);
  } catch (const std::exception& error) {  // a bad request never takes the service down
    set_message(response, fivebar_PLAN_INTERNAL_ERROR,
                std::string("planner failed: ") + error.what());
  }
  job.validation_time = std::chrono::duration<double>(Clock::now() - job.received).count();
  if (valid) {
    std::unique_lock lock(queue_mutex_);
    if (queue_.size() < options_.queue) {
      queue_.push_back(std::move(job));
      queued_ = queue_.size();
      const bool wake = queue_.size() > polling_;
      lock.unlock();
      if (wake) queue_ready_.notify_one();
      return;
    }
    const std::size_t waiting = queue_.size();
    lock.unlock();
    set_message(response, fivebar_PLAN_BUSY,
                "planner " + instance_id_ + " is busy: " + std::to_string(waiting) +
                    " requests queued, " + std::to_string(options_.workers) +
                    " workers busy; retry later with a new request id");
  }
  response.planning_time = job.validation_time;
  const std::string refusal = describe_refusal(response);
  server_.reply_or_defer(std::move(job.response));
  if (!refusal.empty()) logger_->info("{}", refusal);
}

void PlannerService::poll_queue() {
  {
    std::scoped_lock lock(queue_mutex_);
    ++polling_;
  }
  const auto end = Clock::now() + std::chrono::duration<double, std::micro>(options_.idle_spin_us);
  while (queued_.load(std::memory_order_relaxed) == 0 && !stop_ && Clock::now() < end)
    std::this_thread::yield();
  std::scoped_lock lock(queue_mutex_);
  --polling_;
}

void PlannerService::work() {
  for (;;) {
    Job job;
    {
      std::unique_lock lock(queue_mutex_);
      queue_ready_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      queued_ = queue_.size();
      ++busy_;
    }
    const auto started = Clock::now();
    try {
      plan(job);
    } catch (const std::exception& error) {  // a bad request never takes a worker down
      dds::resize(job.response->points, 0);
      set_message(*job.response, fivebar_PLAN_INTERNAL_ERROR,
                  std::string("planner failed: ") + error.what());
    }
    job.response->planning_time =
        job.validation_time + std::chrono::duration<double>(Clock::now() - started).count();
    const std::string refusal = describe_refusal(*job.response);
    const std::uint64_t request_id = job.response->request_id;
    try {
      server_.reply(std::move(job.response));
    } catch (const std::exception& error) {
      logger_->error("reply to request {} failed: {}", request_id, error.what());
    }
    if (!refusal.empty()) logger_->info("{}", refusal);
    {
      std::scoped_lock lock(queue_mutex_);
      --busy_;
    }
    poll_queue();
  }
}

std::string PlannerService::describe_refusal(const fivebar_PlanResponse& response) {
  if (response.status == fivebar_PLAN_OK) return {};
  return "request " + std::to_string(response.request_id) + " of " +
         std::string(dds::view(response.client_id)) + ": " +
         std::string(wire::status_name(response.status)) + ": " +
         std::string(dds::view(response.message));
}

std::optional<PlannerService::Environment> PlannerService::environment_for(
    const fivebar_PlanRequest& request, std::string& problem) const {
  std::scoped_lock lock(environment_mutex_);
  const auto known = [&] {  // for the messages only: not built on the request path
    std::string names;
    for (const auto& [id, versions] : environments_) names += (names.empty() ? "" : ", ") + id;
    return names.empty() ? std::string("none") : names;
  };
  std::string robot_id{dds::view(request.robot_id)};
  if (robot_id.empty()) {
    if (environments_.size() != 1) {
      problem = "robot_id is empty but the planner knows " + std::to_string(environments_.size()) +
                " robots (" + known() + ")";
      return std::nullopt;
    }
    robot_id = environments_.begin()->first;
  }
  const auto it = environments_.find(robot_id);
  if (it == environments_.end()) {
    problem = "unknown robot '" + robot_id + "' (the planner has maps of: " + known() + ")";
    return std::nullopt;
  }
  if (request.environment_version == 0) return it->second.back();
  std::string versions;
  for (const Environment& environment : it->second) {
    if (environment.version == request.environment_version) return environment;
    versions += (versions.empty() ? "" : ", ") + std::to_string(environment.version);
  }
  problem = "environment_version " + std::to_string(request.environment_version) + " of robot " +
            robot_id + " is unknown (known: " + versions + ")";
  return std::nullopt;
}

std::optional<kinematics::Joints> PlannerService::current_position(
    const std::string& robot_id) const {
  const auto latest = joint_reader_.read_loan<16>();  // the latest sample of each robot
  for (std::size_t i = 0; i < latest.size(); ++i) {
    if (!latest.valid(i) || latest.info(i).instance_state != DDS_IST_ALIVE) continue;
    if (dds::view(latest[i].robot_id) == robot_id)
      return kinematics::Joints(latest[i].position[0], latest[i].position[1]);
  }
  return std::nullopt;
}

bool PlannerService::check_request(const fivebar_PlanRequest& request,
                                   fivebar_PlanResponse& response, Job& job) const {
  const auto refuse = [&](fivebar_PlanStatus status, const std::string& message) {
    set_message(response, status, message);
    return false;
  };
  std::string problem;
  std::optional<Environment> environment = environment_for(request, problem);
  if (!environment) return refuse(fivebar_PLAN_INVALID_REQUEST, problem);
  response.environment_version = environment->version;
  const std::optional<kinematics::Joints> current =
      request.start_from_current ? current_position(environment->robot->name) : std::nullopt;
  wire::RequestCheck check =
      wire::query_from_request(request, *environment->robot, options_.defaults, current);
  if (!check.ok()) return refuse(check.status, check.message);
  trajectory::Admission admission = environment->planner->admit(std::move(check.query));
  if (!admission.ok()) return refuse(wire::status_to_wire(admission.status), admission.message);
  job.environment = std::move(*environment);
  job.admission = std::move(admission);
  return true;
}

void PlannerService::plan(Job& job) const {
  // The request's timeout counts from its arrival: time in the queue is planning time spent.
  const double timeout = job.admission.query.timeout;
  const trajectory::Termination termination(
      job.received +
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout)),
      &stop_);
  if (Clock::now() > termination.deadline()) {
    const double waited = std::chrono::duration<double>(Clock::now() - job.received).count();
    return set_message(*job.response, fivebar_PLAN_TIMEOUT,
                       "waited " + std::to_string(waited) +
                           " s in the queue, longer than the timeout of " +
                           std::to_string(timeout) + " s");
  }
  const trajectory::PlanOutcome outcome = job.environment.planner->plan(job.admission, termination);
  wire::outcome_to_response(outcome, *job.response);
}

void PlannerService::watch_environment() {
  dds::SampleBuffer<fivebar_JointSpaceMap> maps(4);
  dds::SampleBuffer<fivebar_ObstacleSet> sets(16);
  while (!stop_) {
    static_cast<void>(map_reader_.wait_for_data(DDS_MSECS(100)));
    std::vector<std::string> touched;
    while (obstacle_reader_.take(sets).count > 0) {
      for (std::size_t i = 0; i < sets.size(); ++i) {
        if (!sets.valid(i)) continue;
        const fivebar_ObstacleSet& set = sets[i];
        const std::string robot_id{dds::view(set.robot_id)};
        try {
          obstacle_sets_[robot_id][set.environment_version] =
              wire::obstacles_from_wire(set.obstacles, set.tool_radius, set.links_must_clear);
          touched.push_back(robot_id);
        } catch (const std::exception& error) {
          logger_->error("obstacle set {} of robot {} unusable: {}", set.environment_version,
                         robot_id, error.what());
        }
      }
    }
    while (map_reader_.take(maps).count > 0) {
      for (std::size_t i = 0; i < maps.size(); ++i) {
        if (!maps.valid(i)) continue;
        const fivebar_JointSpaceMap& map = maps[i];
        const std::string robot_id{dds::view(map.robot_id)};
        const std::uint32_t n = map.size[0];
        if (map.size[1] != n || map.states._length != std::size_t(n) * n) {
          logger_->error("map {} of robot {} ignored: {} states for {} x {} cells",
                         map.environment_version, robot_id, map.states._length, map.size[0],
                         map.size[1]);
          continue;
        }
        PendingMap pending{
            map.environment_version, std::string(dds::view(map.content_hash)), map.resolution,
            std::vector<kinematics::CellState>(map.states._length, kinematics::CellState::Blocked)};
        for (std::uint32_t i1 = 0; i1 < n; ++i1) {
          for (std::uint32_t i3 = 0; i3 < n; ++i3) {
            const auto state = map.states._buffer[std::size_t(i3) * n + i1];
            pending.states[std::size_t(i1) * n + i3] =
                state == fivebar_CELL_FREE         ? kinematics::CellState::Free
                : state == fivebar_CELL_RESTRICTED ? kinematics::CellState::Restricted
                                                   : kinematics::CellState::Blocked;
          }
        }
        pending_maps_[robot_id] = std::move(pending);
        touched.push_back(robot_id);
      }
    }
    for (const std::string& robot_id : touched) {
      if (stop_) return;
      try_build(robot_id);
    }
  }
}

void PlannerService::try_build(const std::string& robot_id) {
  const auto pending = pending_maps_.find(robot_id);
  if (pending == pending_maps_.end()) return;
  auto& sets = obstacle_sets_[robot_id];
  const auto set = sets.find(pending->second.version);
  if (set == sets.end()) return;  // the obstacle set of this version has not arrived yet
  const PendingMap map = std::move(pending->second);
  pending_maps_.erase(pending);
  if (Adoption adoption = adoption_of(robot_id, map.version, map.content_hash);
      adoption.verdict != Adoption::Verdict::Adopt) {
    if (adoption.verdict == Adoption::Verdict::Refuse) logger_->error("{}", adoption.reason);
    std::scoped_lock lock(environment_mutex_);
    if (adoption.verdict == Adoption::Verdict::Refuse)
      environment_problems_[robot_id] = std::move(adoption.reason);
    return;
  }
  const auto model = models_.find(robot_id);
  if (model == models_.end()) {
    logger_->warn("map of robot {} ignored: plannerd has no model of it (give --robot)", robot_id);
    return;
  }
  const workspace::GridSpec grid = workspace::GridSpec::from_resolution(map.resolution);
  const std::string hash = wire::environment_hash(*model->second, set->second, grid.cells_per_turn);
  if (hash != map.content_hash) {
    logger_->error(
        "map {} of robot {} ignored: local description and obstacles hash to {} (descriptions "
        "differ)",
        map.content_hash, robot_id, hash);
    return;
  }
  const auto started = Clock::now();
  Environment environment;
  environment.version = map.version;
  environment.content_hash = hash;
  environment.robot = model->second;
  try {
    const kinematics::FiveBar five_bar(*model->second);
    environment.planner = std::make_shared<const trajectory::TrajectoryPlanner>(
        *model->second, workspace::JointMap::from_states(five_bar, grid, map.states), set->second);
  } catch (const std::exception& error) {
    logger_->error("environment {} of robot {}: planner not built: {}", map.version, robot_id,
                   error.what());
    return;
  }
  logger_->info("robot {} version {}: planner ready on map {} (built in {:.3f} s)", robot_id,
                map.version, hash, std::chrono::duration<double>(Clock::now() - started).count());
  std::erase_if(sets, [&](const auto& entry) { return entry.first < map.version; });
  std::scoped_lock lock(environment_mutex_);
  environment_problems_.erase(robot_id);
  auto& versions = environments_[robot_id];
  versions.push_back(std::move(environment));
  while (versions.size() > options_.versions_kept) versions.pop_front();
}

PlannerService::Adoption PlannerService::adoption_of(const std::string& robot_id,
                                                     std::uint64_t version,
                                                     const std::string& content_hash) const {
  std::scoped_lock lock(environment_mutex_);
  const auto held = environments_.find(robot_id);
  if (held == environments_.end() || held->second.empty()) return {};
  const Environment& newest = held->second.back();
  const std::string map =
      "map version " + std::to_string(version) + " (" + content_hash + ") of robot " + robot_id;
  if (version < newest.version) {
    return {Adoption::Verdict::Refuse, map + " refused: this planner plans on version " +
                                           std::to_string(newest.version) +
                                           " and never goes back to an older one (envd restarted "
                                           "without its state?); restart plannerd "
                                           "to accept it"};
  }
  if (version == newest.version && content_hash != newest.content_hash) {
    return {Adoption::Verdict::Refuse, map + " refused: version " + std::to_string(version) +
                                           " is already the map " + newest.content_hash};
  }
  if (version == newest.version)
    return {Adoption::Verdict::AlreadyHeld, {}};  // envd published it again
  return {};
}

}  // namespace fivebar::plannerd
