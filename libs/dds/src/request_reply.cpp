#include "fivebar/dds/request_reply.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>

namespace fivebar::dds {
namespace {

std::string seconds(dds_duration_t duration) {
  const double s = static_cast<double>(duration) * 1e-9;
  std::string text = std::to_string(s);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.back() == '.') text.pop_back();
  return text + " s";
}

}  // namespace

std::string default_client_id() {
  static std::atomic<unsigned> counter{0};
  char host[65] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  const std::string suffix = "-" + std::to_string(getpid()) + "-" + std::to_string(++counter);
  std::string name(host, strnlen(host, sizeof host));
  if (name.empty()) name = "host";
  name.resize(std::min(name.size(), 64 - suffix.size()));
  return name + suffix;
}

std::uint64_t clock_seeded_id() noexcept {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

std::string_view call_status_name(CallStatus status) noexcept {
  switch (status) {
    case CallStatus::Ok:
      return "ok";
    case CallStatus::NoServer:
      return "no_server";
    case CallStatus::Timeout:
      return "timeout";
    case CallStatus::Error:
      return "error";
  }
  return "unknown";
}

void CallOptions::validate() const {
  if (attempt_timeout <= 0) throw UsageError("attempt timeout must be positive");
  if (match_timeout <= 0) throw UsageError("match timeout must be positive");
  if (attempts < 1)
    throw UsageError("attempts must be at least 1, got " + std::to_string(attempts));
  if (resend_interval <= 0 || resend_window <= 0)
    throw UsageError("resend interval and window must be positive");
}

void ServerOptions::validate() const {
  if (cache_per_client < 1) throw UsageError("cache_per_client must be at least 1");
  if (max_clients < 1) throw UsageError("max_clients must be at least 1");
  if (cache_bytes < 1) throw UsageError("cache_bytes must be at least 1");
  if (reply_match_timeout < 0) throw UsageError("reply_match_timeout must not be negative");
}

namespace detail {

std::string no_server_message(const Endpoints& endpoints, dds_duration_t timeout) {
  return "no server reads '" + endpoints.request_topic + "' and writes '" + endpoints.reply_topic +
         "' (waited " + seconds(timeout) + ")";
}

std::string timeout_message(const Endpoints& endpoints, int attempts,
                            dds_duration_t attempt_timeout) {
  return "no reply on '" + endpoints.reply_topic + "' after " + std::to_string(attempts) +
         " attempt(s) of " + seconds(attempt_timeout);
}

}  // namespace detail
}  // namespace fivebar::dds
