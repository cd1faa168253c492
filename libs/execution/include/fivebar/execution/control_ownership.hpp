#pragma once

// Who holds the control of one robot (issue 19): the client whose motion commands (execute,
// stop, hold, reset) fivebar-execd accepts. A value without DDS and without a clock of its own:
// the service hands it the commands, the ends of runs and the end of the holder's lease (the
// liveliness of the writer of its latest take), and publishes what it holds.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/execution/executor.hpp"

namespace fivebar::execution {

using WallClock = std::chrono::system_clock;

/// The holder of a robot's control; an empty client_id: nobody holds it (free).
struct ControlHolder {
  std::string client_id;
  std::string host;               ///< as the holder's command said
  WallClock::time_point since{};  ///< when it took control
  CommandKey lease;               ///< the command whose writer's liveliness keeps control
  bool for_run = false;           ///< taken by an execute: released once its runs are over
  std::vector<CommandKey> runs;   ///< for_run: the holder's executions pending or running

  bool held() const noexcept { return !client_id.empty(); }
  /// Seconds since 1970-01-01 UTC of `since`; 0 when free.
  double since_seconds() const noexcept;
};

/// The answer to a client: allowed, or why not (naming the holder).
struct ControlDecision {
  bool allowed = true;
  std::string refusal;

  bool ok() const noexcept { return allowed; }
};

/// "2026-12-20 18:40:02 UTC".
std::string utc_text(WallClock::time_point time);

class ControlOwnership {
 public:
  static constexpr std::size_t kMaxRuns = 8;  ///< the oldest run is forgotten beyond this

  /// `robot_id` names the robot in refusals.
  explicit ControlOwnership(std::string robot_id);

  /// May `client_id` send a motion command now: nobody holds control, or it does.
  ControlDecision may_command(std::string_view client_id) const;
  /// TAKE_CONTROL: a free robot, or one the client holds, is held by it until it releases (the
  /// lease moves to `key`; a control held for a run becomes one held until released).
  ControlDecision take(const CommandKey& key, std::string_view host, WallClock::time_point now);
  /// RELEASE_CONTROL: the holder's frees the robot; on a free robot it changes nothing.
  ControlDecision release(std::string_view client_id);
  /// An EXECUTE `key` that may_command allowed is on its way: a free robot is held for its run
  /// (until released when `keep_control`); the holder's execution joins its runs.
  void executing(const CommandKey& key, std::string_view host, bool keep_control,
                 WallClock::time_point now);
  /// Execution `key` ended or was refused: a control held for runs is released with the last.
  void run_over(const CommandKey& key);
  /// The holder's lease ended (its client killed, hung or gone): the robot is free.
  void lease_lost();

  const ControlHolder& holder() const noexcept { return holder_; }
  /// +1 at every change of the holder (client, since or for_run).
  std::uint64_t changes() const noexcept { return changes_; }
  /// The last change in words; empty before the first.
  const std::string& last_change() const noexcept { return last_change_; }

  /// Throws std::logic_error when the holder is inconsistent (runs without a run holder, ids
  /// longer than the wire's 64 characters).
  void validate() const;

 private:
  void hold(const CommandKey& key, std::string_view host, WallClock::time_point now, bool for_run);
  void free(std::string change);
  ControlDecision refuse(std::string_view client_id) const;

  std::string robot_id_;
  ControlHolder holder_;
  std::uint64_t changes_ = 0;
  std::string last_change_;
};

}  // namespace fivebar::execution
