#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace fivebar::dds {

/// Owner of a dds_qos_t with chainable setters of the standard policies only.
class Qos {
 public:
  Qos();
  Qos(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos other) noexcept;
  ~Qos();

  Qos& reliable(dds_duration_t max_blocking = DDS_SECS(1));
  Qos& best_effort();
  Qos& volatile_durability();
  Qos& transient_local();
  Qos& keep_last(std::int32_t depth);  ///< per instance; throws UsageError unless depth >= 1
  Qos& keep_all();
  Qos& liveliness_automatic(dds_duration_t lease);
  Qos& partitions(const std::vector<std::string>& names);  ///< empty: the default partition

  const dds_qos_t* get() const noexcept { return qos_; }
  dds_qos_t* get() noexcept { return qos_; }

 private:
  dds_qos_t* qos_;
};

/// QoS profiles named after their use (idl/README.md has the table).
enum class Profile {
  Command,    ///< reliable, volatile; readers keep-last 1 per instance, writers keep-all: requests,
              ///< replies, commands, acks
  State,      ///< reliable, volatile, keep-last 1 per instance: joint state (1 kHz), status
  Durable,    ///< reliable, transient-local, keep-last 1: maps, descriptions, service status
  Telemetry,  ///< best-effort, volatile, keep-last 1: decimated monitor streams
};

/// Liveliness lease every writer offers: a reader learns within this time that a writer is gone.
inline constexpr dds_duration_t kLivelinessLease = DDS_SECS(1);

std::string_view profile_name(Profile profile) noexcept;
/// Writer QoS of a profile: adds the automatic liveliness lease (and keep-all history to command).
Qos writer_qos(Profile profile);
/// Reader QoS of a profile: requests no lease, so it matches writers of any vendor and any lease.
Qos reader_qos(Profile profile);

/// The standard policies of a QoS on one line, e.g. "reliability: reliable 1 s, durability:
/// volatile, history: keep_last 1, liveliness: automatic 1 s, partitions: [replay]" (unset policies
/// left out).
std::string describe_qos(const dds_qos_t* qos);

}  // namespace fivebar::dds
