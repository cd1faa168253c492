#include "fivebar/execution/control_ownership.hpp"

#include <algorithm>
#include <ctime>
#include <stdexcept>
#include <utility>

namespace fivebar::execution {
namespace {

constexpr std::size_t kMaxName = kClientIdSize - 1;  ///< the wire's string<64>

std::string describe(const CommandKey& key) {
  return "command " + std::to_string(key.id);
}

}  // namespace

double ControlHolder::since_seconds() const noexcept {
  if (!held()) return 0.0;
  return std::chrono::duration<double>(since.time_since_epoch()).count();
}

std::string utc_text(WallClock::time_point time) {
  const std::time_t seconds = WallClock::to_time_t(time);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &utc);
  return {text, n};
}

ControlOwnership::ControlOwnership(std::string robot_id) : robot_id_(std::move(robot_id)) {}

ControlDecision ControlOwnership::refuse(std::string_view client_id) const {
  return {false, robot_id_ + " is controlled by " + holder_.client_id +
                     (holder_.host.empty() ? std::string() : " on " + holder_.host) + " since " +
                     utc_text(holder_.since) + (holder_.for_run ? " (for its run)" : "") +
                     ", not by " + std::string(client_id) +
                     ": its holder releases it (fivebar control release), or loses it once its "
                     "client ends"};
}

ControlDecision ControlOwnership::may_command(std::string_view client_id) const {
  if (!holder_.held() || holder_.client_id == client_id) return {};
  return refuse(client_id);
}

void ControlOwnership::hold(const CommandKey& key, std::string_view host, WallClock::time_point now,
                            bool for_run) {
  const bool same_holder = holder_.held() && holder_.client_id == key.client_id();
  const bool changed = !same_holder || holder_.for_run != for_run;
  if (!same_holder) {
    holder_ = {};
    holder_.client_id = std::string(key.client_id());
    holder_.since = now;
  }
  holder_.host = std::string(host.substr(0, kMaxName));
  holder_.lease = key;
  holder_.for_run = for_run;
  if (!for_run) holder_.runs.clear();
  if (!changed) return;
  ++changes_;
  last_change_ = "taken by " + holder_.client_id +
                 (holder_.host.empty() ? "" : " on " + holder_.host) +
                 (for_run ? " for the run of " + describe(key) : "");
}

void ControlOwnership::free(std::string change) {
  holder_ = {};
  ++changes_;
  last_change_ = std::move(change);
}

ControlDecision ControlOwnership::take(const CommandKey& key, std::string_view host,
                                       WallClock::time_point now) {
  const ControlDecision allowed = may_command(key.client_id());
  if (allowed.ok()) hold(key, host, now, false);
  return allowed;
}

ControlDecision ControlOwnership::release(std::string_view client_id) {
  const ControlDecision allowed = may_command(client_id);
  if (allowed.ok() && holder_.held()) free("released by " + holder_.client_id);
  return allowed;
}

void ControlOwnership::executing(const CommandKey& key, std::string_view host, bool keep_control,
                                 WallClock::time_point now) {
  if (!may_command(key.client_id()).ok()) return;
  if (!holder_.held() || (holder_.for_run && keep_control)) {
    hold(key, host, now, !keep_control);
  }
  if (!holder_.for_run) return;
  holder_.lease = key;  // a control held for runs lasts while the client of the latest is alive
  if (holder_.runs.size() == kMaxRuns) holder_.runs.erase(holder_.runs.begin());
  holder_.runs.push_back(key);
}

void ControlOwnership::run_over(const CommandKey& key) {
  if (!holder_.for_run) return;
  const auto run = std::find(holder_.runs.begin(), holder_.runs.end(), key);
  if (run == holder_.runs.end()) return;
  holder_.runs.erase(run);
  if (holder_.runs.empty())
    free("released: the run of " + describe(key) + " of " + holder_.client_id + " is over");
}

void ControlOwnership::lease_lost() {
  if (holder_.held()) free(holder_.client_id + " lost (liveliness): control released");
}

void ControlOwnership::validate() const {
  if (holder_.client_id.size() > kMaxName || holder_.host.size() > kMaxName) {
    throw std::logic_error("control holder: client id or host above 64 characters");
  }
  if (!holder_.held() && (holder_.for_run || !holder_.runs.empty() || !holder_.host.empty())) {
    throw std::logic_error("control holder: a free robot with a host or runs");
  }
  if (!holder_.for_run && !holder_.runs.empty()) {
    throw std::logic_error("control holder: runs kept for a control that is not held for a run");
  }
  if (holder_.held() && holder_.lease.client_id() != holder_.client_id) {
    throw std::logic_error("control holder: its lease is another client's command");
  }
  if (holder_.runs.size() > kMaxRuns)
    throw std::logic_error("control holder: more runs than kMaxRuns");
}

}  // namespace fivebar::execution
