#include "fivebar/dds/qos.hpp"

#include <cstdio>
#include <utility>

#include "fivebar/dds/error.hpp"

namespace fivebar::dds {

Qos::Qos() : qos_(dds_create_qos()) {}
Qos::Qos(const Qos& other) : qos_(dds_create_qos()) {
  check(dds_copy_qos(qos_, other.qos_), "copy QoS");
}
Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
Qos& Qos::operator=(Qos other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}
Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}

Qos& Qos::reliable(dds_duration_t max_blocking) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, max_blocking);
  return *this;
}
Qos& Qos::best_effort() {
  dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::volatile_durability() {
  dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
  return *this;
}
Qos& Qos::transient_local() {
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}
Qos& Qos::keep_last(std::int32_t depth) {
  if (depth < 1)
    throw UsageError("keep-last history depth must be at least 1, got " + std::to_string(depth));
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::keep_all() {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::liveliness_automatic(dds_duration_t lease) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, lease);
  return *this;
}
Qos& Qos::partitions(const std::vector<std::string>& names) {
  std::vector<const char*> pointers;
  pointers.reserve(names.size());
  for (const auto& name : names) pointers.push_back(name.c_str());
  dds_qset_partition(qos_, static_cast<uint32_t>(pointers.size()), pointers.data());
  return *this;
}

std::string_view profile_name(Profile profile) noexcept {
  switch (profile) {
    case Profile::Command:
      return "command";
    case Profile::State:
      return "state";
    case Profile::Durable:
      return "durable";
    case Profile::Telemetry:
      return "telemetry";
  }
  return "unknown";
}

Qos reader_qos(Profile profile) {
  Qos qos;
  qos.keep_last(1);
  switch (profile) {
    case Profile::Command:
    case Profile::State:
      qos.reliable().volatile_durability();
      break;
    case Profile::Durable:
      qos.reliable().transient_local();
      break;
    case Profile::Telemetry:
      qos.best_effort().volatile_durability();
      break;
  }
  return qos;
}

Qos writer_qos(Profile profile) {
  Qos qos = reader_qos(profile);
  // Each request or reply is an instance of its own. Cyclone 0.10 asks readers to acknowledge a
  // keep-last writer only after 80 ms without a write, so under a steady stream of calls such a
  // writer kept every sample it ever sent; a keep-all writer is acknowledged as it goes (its
  // watermarks), and readers still see one sample per instance.
  if (profile == Profile::Command) qos.keep_all();
  qos.liveliness_automatic(kLivelinessLease);
  return qos;
}

namespace {
std::string duration_text(dds_duration_t duration) {
  if (duration == DDS_INFINITY) return "inf";
  char text[32];
  std::snprintf(text, sizeof text, "%g s", static_cast<double>(duration) * 1e-9);
  return text;
}
}  // namespace

std::string describe_qos(const dds_qos_t* qos) {
  std::string text;
  const auto add = [&](const std::string& policy) { text += (text.empty() ? "" : ", ") + policy; };
  dds_reliability_kind_t reliability{};
  dds_duration_t max_blocking = 0;
  if (dds_qget_reliability(qos, &reliability, &max_blocking)) {
    add(reliability == DDS_RELIABILITY_RELIABLE
            ? "reliability: reliable " + duration_text(max_blocking)
            : std::string("reliability: best_effort"));
  }
  dds_durability_kind_t durability{};
  if (dds_qget_durability(qos, &durability)) {
    static constexpr const char* kNames[] = {"volatile", "transient_local", "transient",
                                             "persistent"};
    add(std::string("durability: ") + kNames[durability]);
  }
  dds_history_kind_t history{};
  int32_t depth = 0;
  if (dds_qget_history(qos, &history, &depth)) {
    add(history == DDS_HISTORY_KEEP_ALL ? std::string("history: keep_all")
                                        : "history: keep_last " + std::to_string(depth));
  }
  dds_liveliness_kind_t liveliness{};
  dds_duration_t lease = 0;
  if (dds_qget_liveliness(qos, &liveliness, &lease)) {
    static constexpr const char* kNames[] = {"automatic", "manual_by_participant",
                                             "manual_by_topic"};
    add(std::string("liveliness: ") + kNames[liveliness] + " " + duration_text(lease));
  }
  dds_duration_t deadline = 0;
  if (dds_qget_deadline(qos, &deadline) && deadline != DDS_INFINITY)
    add("deadline: " + duration_text(deadline));
  uint32_t count = 0;
  char** names = nullptr;
  if (dds_qget_partition(qos, &count, &names)) {
    std::string list;
    for (uint32_t i = 0; i < count; ++i) {
      list += (i == 0 ? "" : ",") + std::string(names[i]);
      dds_free(names[i]);
    }
    dds_free(names);
    add("partitions: [" + list + "]");
  }
  return text;
}

}  // namespace fivebar::dds
