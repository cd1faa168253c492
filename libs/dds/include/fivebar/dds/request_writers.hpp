#pragma once

// Who wrote each recent request of a topic, and whether that writer is still alive: for a server
// whose work outlives the request (a repeated motion) and must end once its client is gone.

#include <dds/dds.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/dds/topic_entry.hpp"

namespace fivebar::dds {

/// What is known of the writer of a request.
enum class WriterLiveliness {
  Unknown,  ///< its request not taken yet, or its writer not seen by the listener
  Alive,    ///< matched, its liveliness lease holds
  Lost,     ///< its lease ended (a killed client) or it left (deleted, its participant gone)
};

/// A reader of its own on a request topic (default partition, the topic's reader QoS; samples
/// taken serialized and never decoded), which keeps the writer (publication handle) of the last
/// `capacity` requests and follows every matched writer's liveliness with a listener.
/// Threads: take() and liveliness() on one thread of the owner's; the listener runs on Cyclone's.
class RequestWriters {
 public:
  static constexpr std::size_t kMaxWriters = 4096;  ///< lost writers are forgotten beyond this

  /// `topic` is a request topic of the contract: its key is a string<64> client_id, then the id.
  RequestWriters(const Participant& participant, const TopicEntry& topic,
                 std::size_t capacity = 64);
  /// Returns once a listener call in progress has ended.
  ~RequestWriters();
  RequestWriters(const RequestWriters&) = delete;
  RequestWriters& operator=(const RequestWriters&) = delete;

  /// Takes the requests that arrived and notes who wrote them.
  void take();
  /// Of the writer of request (client_id, id).
  WriterLiveliness liveliness(std::string_view client_id, std::uint64_t id) const;
  /// The writer (publication handle) of request (client_id, id) while it is among the last
  /// `capacity` taken; 0 otherwise. For an owner that follows one writer longer than that.
  dds_instance_handle_t writer_of(std::string_view client_id, std::uint64_t id) const;
  /// Of `writer` (a writer_of answer); unknown for 0.
  WriterLiveliness liveliness(dds_instance_handle_t writer) const;

 private:
  struct Written {
    std::string client_id;
    std::uint64_t id = 0;
    dds_instance_handle_t writer = 0;
  };

  static void on_liveliness_changed(dds_entity_t reader, dds_liveliness_changed_status_t status,
                                    void* self) noexcept;
  void note(SerializedView bytes, const dds_sample_info_t& info);

  UntypedTopic topic_;
  SerializedReader reader_;
  std::vector<Written> recent_;  ///< a ring of the last requests taken
  std::size_t next_ = 0;         ///< where the next one goes in recent_
  mutable std::mutex mutex_;     ///< alive_, between the listener and the owner's thread
  std::map<dds_instance_handle_t, bool> alive_;  ///< every writer the listener saw: alive or not
};

}  // namespace fivebar::dds
