#pragma once

#include <dds/dds.h>

#include <optional>
#include <string>
#include <vector>

namespace fivebar::dds {

/// GUID of a participant, as discovery reports it (standard DDS built-in topic data).
using ParticipantKey = dds_guid_t;

bool same_participant(const ParticipantKey& a, const ParticipantKey& b) noexcept;
bool contains(const std::vector<ParticipantKey>& keys, const ParticipantKey& key) noexcept;

/// Participants of the readers matched with a writer now.
std::vector<ParticipantKey> reader_participants(dds_entity_t writer);
/// Participants of the writers matched with a reader now.
std::vector<ParticipantKey> writer_participants(dds_entity_t reader);
/// Participant of the matched writer that wrote a sample (its
/// dds_sample_info_t::publication_handle).
std::optional<ParticipantKey> publisher_participant(dds_entity_t reader,
                                                    dds_instance_handle_t publication);
/// The QoS each writer matched with a reader offers now (describe_qos), one string per writer.
std::vector<std::string> matched_writer_qos(dds_entity_t reader);
/// True when one participant has both a reader matched with writer and a writer matched with
/// reader: a server that can hear a request and be heard answering.
bool matched_both_ways(dds_entity_t writer, dds_entity_t reader);

}  // namespace fivebar::dds
