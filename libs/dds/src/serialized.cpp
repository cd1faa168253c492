#include "fivebar/dds/serialized.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <bit>
#include <cstdio>
#include <cstring>

#include "fivebar/dds/topic.hpp"

namespace fivebar::dds {
namespace {

constexpr std::size_t kHeaderSize = 4;
constexpr std::byte kLittleEndianBit{0x01};

// ---- a serdata that only carries bytes, handed to dds_writecdr -------------------------------
// Cyclone converts a serdata of a foreign type into the writer's own type through to_ser_ref and
// the writer type's from_ser_iov (ddsi_serdata_ref_as_type), validating the CDR on the way, so
// these few operations are all a bytes-only serdata needs. It lives on the caller's stack.

struct BytesSerdata {
  ddsi_serdata c;
  const std::byte* data;
  std::uint32_t size;
};

const BytesSerdata& bytes_of(const ddsi_serdata* d) {
  return *reinterpret_cast<const BytesSerdata*>(d);
}

std::uint32_t bytes_size(const ddsi_serdata* d) {
  return bytes_of(d).size;
}
void bytes_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, bytes_of(d).data + off, sz);
}
ddsi_serdata* bytes_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = const_cast<std::byte*>(bytes_of(d).data + off);
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return const_cast<ddsi_serdata*>(d);
}
void bytes_to_ser_unref(ddsi_serdata*, const ddsrt_iovec_t*) {}
void bytes_free(ddsi_serdata*) {}  // on the caller's stack
bool bytes_eqkey(const ddsi_serdata*, const ddsi_serdata*) {
  return false;
}
bool bytes_to_sample(const ddsi_serdata*, void*, void**, void*) {
  return false;
}
bool bytes_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) {
  return false;
}
ddsi_serdata* bytes_to_untyped(const ddsi_serdata*) {
  return nullptr;
}
size_t bytes_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
  const int n =
      std::snprintf(buf, size, "(%u serialized bytes)", static_cast<unsigned>(bytes_size(d)));
  return n < 0 ? 0 : static_cast<size_t>(n);
}
void bytes_get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) {
  std::memset(buf, 0, sizeof *buf);
}

const ddsi_serdata_ops kBytesSerdataOps{
    .eqkey = bytes_eqkey,
    .get_size = bytes_size,
    .from_ser = nullptr,
    .from_ser_iov = nullptr,
    .from_keyhash = nullptr,
    .from_sample = nullptr,
    .to_ser = bytes_to_ser,
    .to_ser_ref = bytes_to_ser_ref,
    .to_ser_unref = bytes_to_ser_unref,
    .to_sample = bytes_to_sample,
    .to_untyped = bytes_to_untyped,
    .untyped_to_sample = bytes_untyped_to_sample,
    .free = bytes_free,
    .print = bytes_print,
    .get_keyhash = bytes_get_keyhash,
#ifdef DDS_HAS_SHM  // Debian's Cyclone has iceoryx support, unused here (no SharedMemory config)
    .get_sample_size = nullptr,
    .from_iox_buffer = nullptr,
#endif
};

const ddsi_sertype_ops kBytesSertypeOps = [] {
  ddsi_sertype_ops ops{};
  ops.version = ddsi_sertype_v0;  // marks the current serdata interface, which the conversion needs
  return ops;
}();

const ddsi_sertype kBytesSertype = [] {
  ddsi_sertype type{};
  type.ops = &kBytesSertypeOps;
  type.serdata_ops = &kBytesSerdataOps;
  return type;
}();

// ---- encapsulation header -------------------------------------------------------------------

/// What the 4-byte header says about the CDR after it.
struct Encapsulation {
  bool little_endian = true;
  std::uint32_t xcdr_version = CDR_ENC_VERSION_1;
  std::uint32_t padding = 0;  ///< bytes at the end that are not data (XCDR2 options)
};

/// The header of plain CDR (the encoding of final types): CDR_BE/LE or CDR2_BE/LE.
bool parse_header(SerializedView bytes, Encapsulation& out) {
  if (bytes.size() < kHeaderSize || bytes[0] != std::byte{0}) return false;
  const auto kind = std::to_integer<unsigned>(bytes[1]);
  if (kind > 1 && kind != 6 && kind != 7) return false;
  out.little_endian = (bytes[1] & kLittleEndianBit) == kLittleEndianBit;
  out.xcdr_version = kind >= 6 ? CDR_ENC_VERSION_2 : CDR_ENC_VERSION_1;
  out.padding = std::to_integer<std::uint32_t>(bytes[3]) & 3u;
  return out.padding <= bytes.size() - kHeaderSize;
}

}  // namespace

UntypedTopic::UntypedTopic(const Participant& participant, std::string name,
                           const dds_topic_descriptor_t* descriptor)
    : Entity(dds_create_topic(participant.handle(), descriptor, name.c_str(), nullptr, nullptr),
             "create topic '" + name + "' of type " +
                 (descriptor != nullptr ? descriptor->m_typename : "?")),
      name_(std::move(name)),
      descriptor_(descriptor) {}

UntypedTopic::UntypedTopic(const Participant& participant, const TopicEntry& entry)
    : UntypedTopic(participant, std::string(entry.name), entry.descriptor) {}

SerializedReader::SerializedReader(dds_entity_t parent, const UntypedTopic& topic, const Qos& qos)
    : Entity(dds_create_reader(parent, topic.handle(), qos.get(), nullptr),
             "create reader on '" + topic.name() + "'"),
      topic_name_(topic.name()),
      data_(handle()) {}

ReadResult SerializedReader::take_into(Sink sink, void* context) noexcept {
  const dds_return_t n =
      dds_takecdr(handle(), serdata_.data(), kBatch, infos_.data(), DDS_ANY_STATE);
  if (n <= 0) return {status(n), 0};
  const auto count = static_cast<std::size_t>(n);
  for (std::size_t i = 0; i < count; ++i) {
    ddsi_serdata* d = serdata_[i];
    if (infos_[i].valid_data) {
      const std::uint32_t size = ddsi_serdata_size(d);
      ddsrt_iovec_t ref{};
      ddsi_serdata* held = ddsi_serdata_to_ser_ref(d, 0, size, &ref);
      sink(context, SerializedView(static_cast<const std::byte*>(ref.iov_base), ref.iov_len),
           infos_[i]);
      ddsi_serdata_to_ser_unref(held, &ref);
    }
    ddsi_serdata_unref(d);
  }
  return {Retcode::Ok, count};
}

LossCounts SerializedReader::losses() const noexcept {
  dds_sample_lost_status_t lost{};
  dds_sample_rejected_status_t rejected{};
  static_cast<void>(dds_get_sample_lost_status(handle(), &lost));
  static_cast<void>(dds_get_sample_rejected_status(handle(), &rejected));
  return {lost.total_count, rejected.total_count};
}

MatchCounts SerializedReader::match_counts() const {
  const auto matched = detail::get_status(dds_get_subscription_matched_status, handle(),
                                          "subscription matched status");
  return {matched.current_count, matched.total_count};
}

Retcode SerializedWriter::write(SerializedView bytes) noexcept {
  if (bytes.size() < kHeaderSize || bytes.size() > UINT32_MAX) return Retcode::BadParameter;
  BytesSerdata serdata{};
  ddsi_serdata_init(&serdata.c, &kBytesSertype, SDK_DATA);
  serdata.data = bytes.data();
  serdata.size = static_cast<std::uint32_t>(bytes.size());
  const dds_return_t code = dds_writecdr(handle(), &serdata.c);
  dds_write_flush(handle());  // writes are batched (Participant)
  return status(code);
}

std::uint32_t SerializedWriter::matched() const {
  return detail::get_status(dds_get_publication_matched_status, handle(),
                            "publication matched status")
      .current_count;
}

bool SerializedWriter::wait_for_acks(dds_duration_t timeout) const noexcept {
  return dds_wait_for_acks(handle(), timeout) == DDS_RETCODE_OK;
}

std::vector<std::byte> serialize(const void* sample, const dds_topic_descriptor_t* descriptor,
                                 Encoding encoding) {
  const bool xcdr2 = encoding == Encoding::Xcdr2;
  dds_ostream_t os;
  dds_ostream_init(&os, 0, xcdr2 ? CDR_ENC_VERSION_2 : CDR_ENC_VERSION_1);
  dds_stream_write(&os, static_cast<const char*>(sample), descriptor->m_ops);
  std::vector<std::byte> bytes(kHeaderSize + os.m_index);
  const bool little = std::endian::native == std::endian::little;
  bytes[1] = std::byte{static_cast<unsigned char>((xcdr2 ? 6 : 0) + (little ? 1 : 0))};
  std::memcpy(bytes.data() + kHeaderSize, os.m_buffer, os.m_index);
  dds_ostream_fini(&os);
  return bytes;
}

bool deserialize(SerializedView bytes, const dds_topic_descriptor_t* descriptor, void* sample) {
  Encapsulation header;
  if (!parse_header(bytes, header)) return false;
  const std::size_t size = bytes.size() - kHeaderSize - header.padding;
  if (size > UINT32_MAX) return false;
  // The stream functions need the data 8-aligned and normalize it in place: work on a copy, with a
  // zeroed word of slack. Cyclone 0.10.2 checks only 4 bytes of room for an XCDR2 8-byte value,
  // then reads and swaps 8 (check_align_prim): on truncated bytes it goes past the end, seen by
  // `used`.
  std::vector<std::uint64_t> aligned((size + 7) / 8 + 1);
  auto* data = reinterpret_cast<char*>(aligned.data());
  std::memcpy(data, bytes.data() + kHeaderSize, size);
  const bool swap = header.little_endian != (std::endian::native == std::endian::little);
  std::uint32_t used = 0;
  if (dds_stream_normalize_data(data, &used, static_cast<std::uint32_t>(size), swap,
                                header.xcdr_version, descriptor->m_ops) == nullptr ||
      used > size) {
    return false;
  }
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(size), data, header.xcdr_version);
  dds_stream_read(&is, static_cast<char*>(sample), descriptor->m_ops);
  dds_istream_fini(&is);
  return true;
}

bool peek_string_and_number(SerializedView bytes, std::string_view& text,
                            std::uint64_t& number) noexcept {
  Encapsulation header;
  if (!parse_header(bytes, header)) return false;
  const std::byte* data = bytes.data() + kHeaderSize;
  const std::size_t size = bytes.size() - kHeaderSize - header.padding;
  const bool swap = header.little_endian != (std::endian::native == std::endian::little);
  // The string: a uint32 length (with the NUL) and the characters.
  std::uint32_t length = 0;
  if (size < sizeof length) return false;
  std::memcpy(&length, data, sizeof length);
  if (swap) length = __builtin_bswap32(length);
  if (length == 0 || length > 65 || sizeof length + length > size) return false;
  const auto* characters = reinterpret_cast<const char*>(data + sizeof length);
  if (characters[length - 1] != '\0') return false;
  // The uint64, aligned to 8 in XCDR1 and to 4 in XCDR2.
  const std::size_t alignment = header.xcdr_version == CDR_ENC_VERSION_1 ? 8 : 4;
  const std::size_t offset = (sizeof length + length + alignment - 1) / alignment * alignment;
  if (offset + sizeof number > size) return false;
  std::uint64_t value = 0;
  std::memcpy(&value, data + offset, sizeof value);
  text = std::string_view(characters, length - 1);
  number = swap ? __builtin_bswap64(value) : value;
  return true;
}

bool peek_request_key(SerializedView bytes, RequestKey& key) noexcept {
  return peek_string_and_number(bytes, key.client_id, key.id);
}

}  // namespace fivebar::dds
