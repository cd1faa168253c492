#include "fivebar/contract/heartbeat.hpp"

#include <unistd.h>

#include <algorithm>

namespace fivebar::contract {

using dds::assign_string;
using dds::Profile;
using dds::UsageError;

std::string host_name() {
  char host[65] = {};
  if (gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return "host";
  return host;
}

void ServiceIdentity::validate() const {
  if (service_name.empty()) throw UsageError("service_name must not be empty");
  fivebar_ServiceStatus probe{};
  assign_string(probe.service_name, service_name, "service_name");
  assign_string(probe.instance_id, instance_id, "instance_id");
  assign_string(probe.version, version, "version");
  assign_string(probe.git_commit, git_commit, "git_commit");
  assign_string(probe.robot_id, robot_id, "robot_id");
}

std::string default_instance_id() {
  const std::string suffix = "-" + std::to_string(getpid());
  std::string host = host_name();
  host.resize(std::min(host.size(), 64 - suffix.size()));
  return host + suffix;
}

Heartbeat::Heartbeat(const dds::Participant& participant, ServiceIdentity identity,
                     std::chrono::milliseconds period)
    : identity_(std::move(identity)),
      period_(period),
      started_(std::chrono::steady_clock::now()),
      topic_(participant, fivebar_topic_names_SERVICE_STATUS),
      writer_(participant, topic_, dds::writer_qos(Profile::Durable)) {
  if (identity_.instance_id.empty()) identity_.instance_id = default_instance_id();
  identity_.validate();
  if (period_ <= std::chrono::milliseconds(0))
    throw UsageError("heartbeat period must be positive");
  assign_string(status_.service_name, identity_.service_name, "service_name");
  assign_string(status_.instance_id, identity_.instance_id, "instance_id");
  assign_string(status_.version, identity_.version, "version");
  assign_string(status_.git_commit, identity_.git_commit, "git_commit");
  assign_string(status_.robot_id, identity_.robot_id, "robot_id");
  static_cast<void>(dds::set_string(status_.host, host_name().substr(0, 64)));
  status_.pid = static_cast<std::uint32_t>(getpid());
  status_.period = std::chrono::duration<double>(period_).count();
  status_.state = fivebar_SERVICE_STARTING;
  {
    std::scoped_lock lock(mutex_);
    publish_locked();
  }
  thread_ = std::thread([this] { run(); });
}

Heartbeat::~Heartbeat() {
  {
    std::scoped_lock lock(mutex_);
    stop_ = true;
    status_.state = fivebar_SERVICE_STOPPING;
    publish_locked();
  }
  wake_.notify_all();
  thread_.join();
  static_cast<void>(writer_.dispose(status_));
}

void Heartbeat::set_state(fivebar_ServiceState state, std::string_view message) {
  std::scoped_lock lock(mutex_);
  status_.state = state;
  static_cast<void>(
      dds::set_string(status_.message, message.substr(0, sizeof status_.message - 1)));
  publish_locked();
}

void Heartbeat::set_load(double load, std::uint32_t queue_depth) {
  std::scoped_lock lock(mutex_);
  status_.load = std::clamp(load, 0.0, 1.0);
  status_.queue_depth = queue_depth;
}

std::uint64_t Heartbeat::count() const {
  std::scoped_lock lock(mutex_);
  return status_.heartbeat_count;
}

void Heartbeat::publish_locked() {
  ++status_.heartbeat_count;
  status_.uptime =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  // A failed heartbeat is retried at the next period; the lease tells clients if it keeps failing.
  static_cast<void>(writer_.write(status_));
}

void Heartbeat::run() {
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, period_, [this] { return stop_; })) publish_locked();
}

ServiceMonitor::ServiceMonitor(const dds::Participant& participant)
    : topic_(participant, fivebar_topic_names_SERVICE_STATUS),
      reader_(participant, topic_, dds::reader_qos(Profile::Durable)) {}

std::vector<ServiceView> ServiceMonitor::alive() {
  std::vector<ServiceView> views;
  reader_.read(buffer_);
  for (std::size_t i = 0; i < buffer_.size(); ++i) {
    if (!buffer_.valid(i) || buffer_.info(i).instance_state != DDS_IST_ALIVE) continue;
    const fivebar_ServiceStatus& s = buffer_[i];
    views.push_back({std::string(dds::view(s.service_name)), std::string(dds::view(s.instance_id)),
                     s.state, std::string(dds::view(s.version)),
                     std::string(dds::view(s.git_commit)), std::string(dds::view(s.host)), s.load,
                     s.heartbeat_count, std::string(dds::view(s.message)),
                     std::string(dds::view(s.robot_id)), s.pid});
  }
  return views;
}

bool ServiceMonitor::has(std::string_view service_name) {
  const auto views = alive();
  return std::any_of(views.begin(), views.end(),
                     [&](const ServiceView& v) { return v.service_name == service_name; });
}

bool ServiceMonitor::wait_for(std::string_view service_name, dds_duration_t timeout) {
  return dds::detail::wait_until([&] { return has(service_name); }, timeout);
}

bool ServiceMonitor::wait_ready(std::span<const std::string_view> service_names,
                                dds_duration_t timeout) {
  return dds::detail::wait_until(
      [&] {
        const auto views = alive();
        return std::all_of(service_names.begin(), service_names.end(), [&](std::string_view name) {
          return std::any_of(views.begin(), views.end(), [&](const ServiceView& v) {
            return v.service_name == name && v.state == fivebar_SERVICE_READY;
          });
        });
      },
      timeout);
}

bool ServiceMonitor::wait_gone(std::string_view service_name, dds_duration_t timeout) {
  return dds::detail::wait_until([&] { return !has(service_name); }, timeout);
}

}  // namespace fivebar::contract
