#pragma once

// Samples as serialized CDR (the bytes on the wire, with their 4-byte encapsulation header), for
// code that stores or forwards data without decoding it: the logger takes them with dds_takecdr,
// replay writes them back with dds_writecdr. Decoding is a separate, explicit step.

#include <dds/dds.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/error.hpp"
#include "fivebar/dds/qos.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/dds/topic.hpp"
#include "fivebar/dds/topic_entry.hpp"

namespace fivebar::dds {

/// Serialized bytes of one sample: encapsulation header (2 bytes kind, 2 bytes options), then CDR.
using SerializedView = std::span<const std::byte>;

/// A topic whose type is given by its descriptor (topics handled by name, e.g. from the catalog).
class UntypedTopic : public Entity {
 public:
  UntypedTopic(const Participant& participant, std::string name,
               const dds_topic_descriptor_t* descriptor);
  UntypedTopic(const Participant& participant, const TopicEntry& entry);
  const std::string& name() const noexcept { return name_; }
  const dds_topic_descriptor_t* descriptor() const noexcept { return descriptor_; }

 private:
  std::string name_;
  const dds_topic_descriptor_t* descriptor_;
};

/// Losses a reader has seen: samples the protocol lost and samples its cache rejected.
struct LossCounts {
  std::uint64_t lost = 0;      ///< DDS sample-lost status, total
  std::uint64_t rejected = 0;  ///< DDS sample-rejected status, total
  std::uint64_t total() const noexcept { return lost + rejected; }
};

/// A reader that hands out samples serialized (dds_takecdr): the payload is never decoded.
class SerializedReader : public Entity {
 public:
  /// Called once per valid sample taken, with bytes that live only during the call.
  using Sink = void (*)(void* context, SerializedView bytes, const dds_sample_info_t& info);
  static constexpr std::uint32_t kBatch = 64;  ///< samples taken per call at most

  template <SubscriberLike S>
  SerializedReader(const S& subscriber, const UntypedTopic& topic, const Qos& qos)
      : SerializedReader(subscriber.handle(), topic, qos) {}

  /// Takes up to kBatch samples and hands the valid ones to on_sample(bytes, info); dispose and
  /// unregister notices (no data) are dropped. Never throws, never allocates.
  template <class F>
  ReadResult take(F& on_sample) noexcept {
    return take_into(
        [](void* context, SerializedView bytes, const dds_sample_info_t& info) {
          (*static_cast<F*>(context))(bytes, info);
        },
        &on_sample);
  }
  ReadResult take_into(Sink sink, void* context) noexcept;
  /// Losses seen since the reader was made (cheap status reads; no allocation).
  LossCounts losses() const noexcept;
  /// Writers matched: now, and ever (a change of either means discovery changed something).
  MatchCounts match_counts() const;
  /// Writers matched now.
  std::uint32_t matched() const { return match_counts().current; }
  /// Triggers while the reader holds samples: attach it to a WaitSet.
  const ReadCondition& data_condition() const noexcept { return data_; }
  const std::string& topic_name() const noexcept { return topic_name_; }

 private:
  SerializedReader(dds_entity_t parent, const UntypedTopic& topic, const Qos& qos);

  std::string topic_name_;
  ReadCondition data_;
  std::array<ddsi_serdata*, kBatch> serdata_{};
  std::array<dds_sample_info_t, kBatch> infos_{};
};

/// A writer of serialized samples (dds_writecdr); Cyclone checks and converts them to the
/// topic's type as if they had arrived from the network.
class SerializedWriter : public Entity {
 public:
  template <PublisherLike P>
  SerializedWriter(const P& publisher, const UntypedTopic& topic, const Qos& qos)
      : Entity(dds_create_writer(publisher.handle(), topic.handle(), qos.get(), nullptr),
               "create writer on '" + topic.name() + "'"),
        topic_name_(topic.name()) {}

  /// Writes one sample; bad_parameter when the bytes are too short, error when Cyclone rejects
  /// them as CDR of the topic's type. Never throws, never allocates beyond Cyclone's own copy.
  [[nodiscard]] Retcode write(SerializedView bytes) noexcept;
  /// Readers matched now.
  std::uint32_t matched() const;
  /// Waits until the matched reliable readers acknowledged everything written; false on timeout.
  bool wait_for_acks(dds_duration_t timeout) const noexcept;
  const std::string& topic_name() const noexcept { return topic_name_; }

 private:
  std::string topic_name_;
};

/// CDR versions of plain (final) types.
enum class Encoding { Xcdr1, Xcdr2 };

/// The serialized form of a sample in this host's byte order, header first; XCDR1 is what a
/// Cyclone 0.10 writer puts on the wire for the contract's final types.
std::vector<std::byte> serialize(const void* sample, const dds_topic_descriptor_t* descriptor,
                                 Encoding encoding = Encoding::Xcdr1);
template <Message T>
std::vector<std::byte> serialize(const T& sample, Encoding encoding = Encoding::Xcdr1) {
  return serialize(&sample, TypeSupport<T>::descriptor, encoding);
}

/// Reads a leading string<64> and the uint64 after it in place (text points into the bytes)
/// without decoding the rest; false when the bytes cannot start so. Never allocates.
bool peek_string_and_number(SerializedView bytes, std::string_view& text,
                            std::uint64_t& number) noexcept;

/// The key of a serialized request, command or reply (client_id, then request_id or
/// command_id), read in place.
struct RequestKey {
  std::string_view client_id;  ///< points into the bytes
  std::uint64_t id = 0;
};
/// Reads the two key fields of a serialized request without decoding the rest; false when the
/// bytes cannot be one. Never allocates.
bool peek_request_key(SerializedView bytes, RequestKey& key) noexcept;

/// Decodes serialized bytes of the descriptor's type into sample, which must be zeroed or hold a
/// sample of that type (its strings and sequences are reused or freed). Returns false, leaving
/// sample as it was, when the bytes are not valid CDR of the type (any byte order, XCDR1 or 2).
bool deserialize(SerializedView bytes, const dds_topic_descriptor_t* descriptor, void* sample);
template <Message T>
bool deserialize(SerializedView bytes, Sample<T>& sample) {
  return deserialize(bytes, TypeSupport<T>::descriptor, sample.get());
}

}  // namespace fivebar::dds
