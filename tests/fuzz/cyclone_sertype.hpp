#pragma once

// Cyclone's own sertype of a contract type, the one its receive path decodes a sample with, for
// the targets of samples as they come off the wire.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <cstdlib>
#include <span>
#include <stdexcept>
#include <string>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/sample.hpp"

namespace fivebar::fuzz {

/// Domain of the participant that lends the CDR targets Cyclone's sertype; it exchanges no data.
constexpr dds_domainid_t kFuzzDomain = 230;

/// Cyclone's default sertype of T's topic (what a reader of T decodes received bytes with),
/// taken from a sample written and taken serialized on a participant of its own. Throws when
/// Cyclone cannot make it.
template <class T>
const ddsi_sertype* cyclone_sertype(const char* topic_name) {
  if (std::getenv("CYCLONEDDS_URI") == nullptr) {
    setenv("CYCLONEDDS_URI", "file://" FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml", 1);
  }
  const dds_entity_t participant = dds_create_participant(kFuzzDomain, nullptr, nullptr);
  const dds_entity_t topic =
      dds_create_topic(participant, dds::TypeSupport<T>::descriptor, topic_name, nullptr, nullptr);
  const dds_entity_t writer = dds_create_writer(participant, topic, nullptr, nullptr);
  const dds_entity_t reader = dds_create_reader(participant, topic, nullptr, nullptr);
  const dds::Sample<T> sample;
  ddsi_serdata* taken = nullptr;
  dds_sample_info_t info{};
  if (participant < 0 || topic < 0 || writer < 0 || reader < 0 ||
      dds_write(writer, sample.get()) < 0 ||
      dds_takecdr(reader, &taken, 1, &info, DDS_ANY_STATE) != 1) {
    throw std::runtime_error("fuzz: no Cyclone sertype for " + std::string(topic_name));
  }
  const ddsi_sertype* type = ddsi_sertype_ref(taken->type);  // lives as long as the process
  ddsi_serdata_unref(taken);
  return type;
}

/// Decodes bytes as a sample arriving on the network would be: from_ser, then to_sample, with
/// the serdata's own type. False when the serdata refuses the bytes.
template <class T>
bool decode_like_a_reader(const ddsi_sertype* type, std::span<const std::byte> bytes,
                          dds::Sample<T>& sample) {
  ddsrt_iovec_t iov{const_cast<std::byte*>(bytes.data()),
                    static_cast<ddsrt_iov_len_t>(bytes.size())};
  ddsi_serdata* serdata = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, bytes.size());
  if (serdata == nullptr) return false;
  const bool ok = ddsi_serdata_to_sample(serdata, sample.get(), nullptr, nullptr);
  ddsi_serdata_unref(serdata);
  return ok;
}

}  // namespace fivebar::fuzz
