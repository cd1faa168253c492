#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "fivebar/workspace/obstacles.hpp"

namespace fivebar::envd {

/// What envd must not forget across a restart, per robot: the obstacle set it applies and the
/// version it published it under (versions only grow, one per accepted obstacle command).
struct RobotState {
  std::string robot_id;
  std::uint64_t environment_version = 1;
  std::string content_hash;  ///< of description, obstacles and grid when the version was given
  workspace::ObstacleSet obstacles;
};

/// A state file that cannot be read or written; the message names the file and what is wrong.
class StateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// envd's state directory: one JSON file per robot (`<robot_id>.json`, exact numbers), written
/// to a temporary file, synced and renamed, so a crash leaves the old state or the new one. A
/// lock file keeps a second envd away from the same directory.
class StateStore {
 public:
  /// Creates the directory and takes its lock; throws StateError when another process holds it.
  explicit StateStore(std::filesystem::path directory);
  ~StateStore();
  StateStore(const StateStore&) = delete;
  StateStore& operator=(const StateStore&) = delete;

  /// The robot's saved state, or none when it was never saved. Throws StateError for a file
  /// that exists but cannot be used (envd must not start as if it had no obstacles).
  std::optional<RobotState> load(const std::string& robot_id) const;
  /// Saves durably before returning; throws StateError.
  void save(const RobotState& state) const;
  std::filesystem::path file_of(const std::string& robot_id) const;
  const std::filesystem::path& directory() const { return directory_; }

 private:
  std::filesystem::path directory_;
  int lock_fd_ = -1;
};

/// The state directory envd uses without --state-dir: systemd's $STATE_DIRECTORY/envd, else
/// /var/lib/fivebar/envd for root, else $XDG_STATE_HOME (or ~/.local/state)/fivebar/envd; one
/// folder per DDS domain below it (domain-N), since each domain is a mesh of its own.
std::filesystem::path default_state_directory(unsigned domain_id);

}  // namespace fivebar::envd
