#include "fivebar/dds/matching.hpp"

#include <algorithm>
#include <cstring>

#include "fivebar/dds/error.hpp"
#include "fivebar/dds/qos.hpp"

namespace fivebar::dds {
namespace {

using MatchedFn = dds_return_t (*)(dds_entity_t, dds_instance_handle_t*, size_t);
using DataFn = dds_builtintopic_endpoint_t* (*)(dds_entity_t, dds_instance_handle_t);

/// f(endpoint) for every endpoint matched with entity now.
template <class F>
void for_each_matched(dds_entity_t entity, MatchedFn matched, DataFn data, const char* what, F f) {
  std::vector<dds_instance_handle_t> handles(16);
  dds_return_t n = check(matched(entity, handles.data(), handles.size()), what);
  while (static_cast<std::size_t>(n) > handles.size()) {
    handles.resize(static_cast<std::size_t>(n));
    n = check(matched(entity, handles.data(), handles.size()), what);
  }
  for (dds_return_t i = 0; i < n; ++i) {
    // A match can end between the two calls: then there is no data, which is not an error.
    if (dds_builtintopic_endpoint_t* endpoint =
            data(entity, handles[static_cast<std::size_t>(i)])) {
      f(*endpoint);
      dds_builtintopic_free_endpoint(endpoint);
    }
  }
}

std::vector<ParticipantKey> matched_participants(dds_entity_t entity, MatchedFn matched,
                                                 DataFn data, const char* what) {
  std::vector<ParticipantKey> keys;
  for_each_matched(entity, matched, data, what, [&](const dds_builtintopic_endpoint_t& endpoint) {
    keys.push_back(endpoint.participant_key);
  });
  return keys;
}

}  // namespace

bool same_participant(const ParticipantKey& a, const ParticipantKey& b) noexcept {
  return std::memcmp(a.v, b.v, sizeof a.v) == 0;
}

bool contains(const std::vector<ParticipantKey>& keys, const ParticipantKey& key) noexcept {
  return std::any_of(keys.begin(), keys.end(),
                     [&](const ParticipantKey& k) { return same_participant(k, key); });
}

std::vector<ParticipantKey> reader_participants(dds_entity_t writer) {
  return matched_participants(writer, dds_get_matched_subscriptions,
                              dds_get_matched_subscription_data, "list matched readers");
}

std::vector<ParticipantKey> writer_participants(dds_entity_t reader) {
  return matched_participants(reader, dds_get_matched_publications,
                              dds_get_matched_publication_data, "list matched writers");
}

std::optional<ParticipantKey> publisher_participant(dds_entity_t reader,
                                                    dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader, publication);
  if (endpoint == nullptr) return std::nullopt;
  const ParticipantKey key = endpoint->participant_key;
  dds_builtintopic_free_endpoint(endpoint);
  return key;
}

std::vector<std::string> matched_writer_qos(dds_entity_t reader) {
  std::vector<std::string> texts;
  for_each_matched(reader, dds_get_matched_publications, dds_get_matched_publication_data,
                   "list matched writers", [&](const dds_builtintopic_endpoint_t& endpoint) {
                     texts.push_back(describe_qos(endpoint.qos));
                   });
  return texts;
}

bool matched_both_ways(dds_entity_t writer, dds_entity_t reader) {
  const auto readers = reader_participants(writer);
  const auto writers = writer_participants(reader);
  return std::any_of(readers.begin(), readers.end(),
                     [&](const ParticipantKey& key) { return contains(writers, key); });
}

}  // namespace fivebar::dds
