#include "envd/environment_service.hpp"

#include <chrono>
#include <cstring>
#include <numbers>
#include <set>
#include <stdexcept>

#include "fivebar/dds/error.hpp"
#include "fivebar/topics.h"
#include "fivebar/wire/environment.hpp"
#include "fivebar/wire/hash.hpp"

namespace fivebar::envd {

namespace {

std::string robot_list(const auto& robots) {
  std::string list;
  for (const auto& robot : robots) list += (list.empty() ? "" : ", ") + robot.id;
  return list;
}

}  // namespace

EnvironmentService::EnvironmentService(const dds::Participant& participant,
                                       EnvironmentOptions options,
                                       std::shared_ptr<spdlog::logger> logger)
    : options_(std::move(options)),
      logger_(std::move(logger)),
      grid_(workspace::GridSpec::from_resolution(
          options_.resolution > 0.0 ? options_.resolution : std::numbers::pi / 180.0)),
      store_(options_.state_dir),
      cache_(options_.cache_dir),
      description_topic_(participant, fivebar_topic_names_ROBOT_DESCRIPTION),
      obstacle_topic_(participant, fivebar_topic_names_OBSTACLE_SET),
      map_topic_(participant, fivebar_topic_names_JOINT_SPACE_MAP),
      description_writer_(participant, description_topic_, dds::writer_qos(dds::Profile::Durable)),
      obstacle_writer_(participant, obstacle_topic_, dds::writer_qos(dds::Profile::Durable)),
      map_writer_(participant, map_topic_, dds::writer_qos(dds::Profile::Durable)),
      server_(participant,
              {fivebar_topic_names_OBSTACLE_COMMAND, fivebar_topic_names_OBSTACLE_REPLY, {}}) {
  std::set<std::string> ids;
  for (const std::string& name : options_.robots) {
    Robot robot;
    robot.model = model::resolve_robot(name);
    robot.id = robot.model.name;
    robot.source = std::filesystem::exists(name) ? std::filesystem::absolute(name).string() : "";
    if (!ids.insert(robot.id).second) throw dds::UsageError("robot '" + robot.id + "' given twice");
    robot.state = restore(robot.model);
    robots_.push_back(std::move(robot));
  }
  if (robots_.empty()) throw dds::UsageError("no robot: give at least one --robot");
}

std::string EnvironmentService::hash_of(const model::RobotModel& model,
                                        const workspace::ObstacleSet& obstacles) const {
  return wire::environment_hash(model, obstacles, grid_.cells_per_turn);
}

RobotState EnvironmentService::restore(const model::RobotModel& model) const {
  std::optional<RobotState> saved = store_.load(model.name);
  if (!saved) {
    RobotState fresh{model.name, 1, hash_of(model, {}), {}};
    store_.save(fresh);
    logger_->info("robot {}: no saved state in {}, starting at version 1 without obstacles",
                  model.name, store_.directory().string());
    return fresh;
  }
  RobotState state = std::move(*saved);
  const std::string hash = hash_of(model, state.obstacles);
  if (hash != state.content_hash) {  // same obstacles, but another description or resolution
    state.environment_version += 1;
    state.content_hash = hash;
    store_.save(state);
    logger_->warn(
        "robot {}: description or map resolution changed since the saved state: version {} now",
        model.name, state.environment_version);
  }
  logger_->info("robot {}: restored version {} with {} obstacles from {}", model.name,
                state.environment_version, state.obstacles.obstacles.size(),
                store_.file_of(model.name).string());
  return state;
}

void EnvironmentService::publish_all() {
  for (Robot& robot : robots_) {
    dds::Sample<fivebar_RobotDescription> description;
    wire::describe_robot(robot.model, robot.id, robot.source, *description);
    description_writer_.write_or_throw(*description);
    publish(robot);
  }
}

std::size_t EnvironmentService::serve(dds_duration_t timeout) {
  const std::size_t handled =
      server_.serve([&](const fivebar_ObstacleCommand& command,
                        fivebar_ObstacleReply& reply) { answer(command, reply); },
                    timeout);
  for (Robot& robot : robots_) {
    if (robot.dirty) publish(robot);
  }
  return handled;
}

EnvironmentService::Robot* EnvironmentService::find_robot(const std::string& id,
                                                          std::string& reason) {
  if (id.empty()) {
    if (robots_.size() == 1) return &robots_.front();
    reason = "robot_id is empty but envd serves " + std::to_string(robots_.size()) +
             " robots: " + robot_list(robots_);
    return nullptr;
  }
  for (Robot& robot : robots_) {
    if (robot.id == id) return &robot;
  }
  reason = "unknown robot '" + id + "' (envd serves: " + robot_list(robots_) + ")";
  return nullptr;
}

void EnvironmentService::answer(const fivebar_ObstacleCommand& command,
                                fivebar_ObstacleReply& reply) {
  std::string reason;
  Robot* robot = find_robot(std::string(dds::view(command.robot_id)), reason);
  if (robot != nullptr) {
    try {
      workspace::ObstacleSet set;
      if (command.action == fivebar_OBSTACLES_REPLACE) {
        set = wire::obstacles_from_wire(command.obstacles, command.tool_radius,
                                        command.links_must_clear);
        const workspace::ObstacleField field(set);  // the checks the map builder makes
      } else if (command.action != fivebar_OBSTACLES_CLEAR) {
        throw std::invalid_argument("unknown action " + std::to_string(int(command.action)));
      }
      // Saved before it is applied or answered: a version is never given to two obstacle sets.
      RobotState next{robot->id, robot->state.environment_version + 1, hash_of(robot->model, set),
                      std::move(set)};
      store_.save(next);
      robot->state = std::move(next);
      robot->dirty = true;
    } catch (const StateError& error) {
      reason = std::string("not applied: the obstacle set could not be saved: ") + error.what();
    } catch (const std::exception& error) {
      reason = error.what();
    }
  }
  const std::string client{dds::view(command.client_id)};
  reply.accepted = reason.empty();
  static_cast<void>(dds::set_string(reply.reason, reason.substr(0, sizeof reply.reason - 1)));
  if (robot != nullptr) {
    static_cast<void>(dds::set_string(reply.robot_id, robot->id));
    reply.environment_version = robot->state.environment_version;
  }
  if (!reply.accepted) {
    logger_->warn("obstacle command {} of {} rejected: {}", command.request_id, client, reason);
    return;
  }
  logger_->info("obstacle command {} of {}: robot {} now has {} obstacles (version {})",
                command.request_id, client, robot->id, robot->state.obstacles.obstacles.size(),
                robot->state.environment_version);
}

void EnvironmentService::publish(Robot& robot) {
  const std::string& hash = robot.state.content_hash;
  const auto started = std::chrono::steady_clock::now();
  MapCache::Found found = cache_.find(hash);
  if (!found.warning.empty()) logger_->warn("{}", found.warning);
  const bool cached = found.map != nullptr;
  if (!cached) {
    found.map = std::make_shared<const MapData>(
        compute_map(robot.model, robot.state.obstacles, grid_, hash, options_.threads));
    if (const std::string warning = cache_.store(found.map); !warning.empty())
      logger_->warn("{}", warning);
  }
  const MapData& data = *found.map;
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (cached) {
    logger_->info(
        "robot {} version {}: map {} from the {} cache in {:.4f} s (computing it took {:.3f} s)",
        robot.id, robot.state.environment_version, hash, found.from_disk ? "disk" : "memory", took,
        data.compute_time);
  } else {
    logger_->info("robot {} version {}: map {} computed in {:.3f} s ({} boxes, {} adjacencies)",
                  robot.id, robot.state.environment_version, hash, data.compute_time,
                  data.boxes.size(), data.adjacency.size() / 2);
  }

  dds::Sample<fivebar_ObstacleSet> obstacles;
  dds::assign_string(obstacles->robot_id, robot.id, "robot_id");
  obstacles->environment_version = robot.state.environment_version;
  wire::obstacles_to_wire(robot.state.obstacles, obstacles->obstacles);
  obstacles->tool_radius = robot.state.obstacles.tool_radius;
  obstacles->links_must_clear = robot.state.obstacles.links_must_clear;
  obstacle_writer_.write_or_throw(*obstacles);

  dds::Sample<fivebar_JointSpaceMap> map;
  dds::assign_string(map->robot_id, robot.id, "robot_id");
  map->environment_version = robot.state.environment_version;
  dds::assign_string(map->content_hash, hash, "content_hash");
  map->resolution = grid_.resolution();
  map->origin[0] = map->origin[1] = -std::numbers::pi;
  map->size[0] = map->size[1] = static_cast<std::uint32_t>(data.cells);
  dds::resize(map->states, static_cast<std::uint32_t>(data.states.size()));
  std::memcpy(map->states._buffer, data.states.data(), data.states.size());
  dds::resize(map->boxes, static_cast<std::uint32_t>(data.boxes.size()));
  std::copy(data.boxes.begin(), data.boxes.end(), map->boxes._buffer);
  dds::resize(map->adjacency, static_cast<std::uint32_t>(data.adjacency.size()));
  std::copy(data.adjacency.begin(), data.adjacency.end(), map->adjacency._buffer);
  map->compute_time = cached ? 0.0 : data.compute_time;
  map_writer_.write_or_throw(*map);
  robot.dirty = false;
}

}  // namespace fivebar::envd
