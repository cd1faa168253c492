#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "envd/environment_state.hpp"
#include "envd/map_cache.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/model/robot_model.hpp"

namespace fivebar::envd {

struct EnvironmentOptions {
  std::vector<std::string> robots{
      "dextar"};                    ///< built-in names or YAML files; robot_id = model name
  double resolution = 0.0;          ///< [rad] per cell; 0: 1 deg
  std::filesystem::path cache_dir;  ///< empty: memory cache only
  std::filesystem::path state_dir;  ///< obstacle sets and versions kept across restarts
  unsigned threads = 0;             ///< map computation threads, 0: one per core
};

/// fivebar-envd: robot descriptions, one obstacle set per robot (updated on
/// fivebar/obstacle_command), and their joint-space maps, published durably.
class EnvironmentService {
 public:
  /// Loads the robots and their saved state (throws model::ModelError, StateError, or
  /// dds::UsageError for a repeated robot id).
  EnvironmentService(const dds::Participant& participant, EnvironmentOptions options,
                     std::shared_ptr<spdlog::logger> logger);

  /// Publishes every robot's description, obstacle set and map (computed or from the cache).
  void publish_all();
  /// Answers obstacle commands for up to timeout, then recomputes and publishes what changed.
  /// Returns the number of commands handled.
  std::size_t serve(dds_duration_t timeout);
  void wake() noexcept { server_.wake(); }
  std::size_t robot_count() const { return robots_.size(); }

 private:
  struct Robot {
    std::string id;
    std::string source;
    model::RobotModel model;
    RobotState state;   ///< obstacles and version, as saved
    bool dirty = true;  ///< obstacle set and map still to publish
  };

  void answer(const fivebar_ObstacleCommand& command, fivebar_ObstacleReply& reply);
  Robot* find_robot(const std::string& id, std::string& reason);
  void publish(Robot& robot);
  /// The robot's state from the store, a new version when the description or grid changed since.
  RobotState restore(const model::RobotModel& model) const;
  std::string hash_of(const model::RobotModel& model,
                      const workspace::ObstacleSet& obstacles) const;

  EnvironmentOptions options_;
  std::shared_ptr<spdlog::logger> logger_;
  workspace::GridSpec grid_;
  std::vector<Robot> robots_;
  StateStore store_;
  MapCache cache_;
  dds::Topic<fivebar_RobotDescription> description_topic_;
  dds::Topic<fivebar_ObstacleSet> obstacle_topic_;
  dds::Topic<fivebar_JointSpaceMap> map_topic_;
  dds::Writer<fivebar_RobotDescription> description_writer_;
  dds::Writer<fivebar_ObstacleSet> obstacle_writer_;
  dds::Writer<fivebar_JointSpaceMap> map_writer_;
  dds::Server<fivebar_ObstacleCommand, fivebar_ObstacleReply> server_;
};

}  // namespace fivebar::envd
