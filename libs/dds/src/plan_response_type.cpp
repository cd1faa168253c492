#include "fivebar/dds/plan_response_type.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/q_radmin.h>
#include <dds/ddsrt/md5.h>
#include <dds/ddsrt/mh3.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>

#include "fivebar/dds/cdr.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/dds/thread_sanitizer.hpp"
#include "fivebar/plan.h"

namespace fivebar::dds {
namespace {

using Response = fivebar_PlanResponse;
using Point = fivebar_TrajectoryPoint;
static_assert(sizeof(Point) == 9 * sizeof(double), "a TrajectoryPoint is 9 doubles, unpadded");

constexpr std::size_t kHeaderSize = 4;  // encapsulation: kind (2 bytes, big-endian), options (2)
constexpr bool kLittleEndianHost = std::endian::native == std::endian::little;
constexpr cdr::Layout kNative{};  // what we write: XCDR1 in this host's byte order

// Highest values of the contract's enums (idl/fivebar/plan.idl): Cyclone rejects larger ones.
constexpr std::uint32_t kMaxStatus = fivebar_PLAN_BUSY;
constexpr std::uint32_t kMaxMethod = fivebar_METHOD_CARTESIAN_PATH;
constexpr std::uint32_t kMaxMode = fivebar_WM_PLUS_PLUS;

// ---- the codec ---------------------------------------------------------------------------------

struct Key {
  char client_id[sizeof Response::client_id];  // zero-filled after the text
  std::uint64_t request_id;
};

bool operator==(const Key& a, const Key& b) noexcept {
  return a.request_id == b.request_id && std::strcmp(a.client_id, b.client_id) == 0;
}

template <std::size_t N>
bool terminated(const char (&field)[N]) noexcept {
  return std::memchr(field, '\0', N) != nullptr;
}

/// What Cyclone's writer refuses too: strings without their NUL, enums out of range.
bool writable(const Response& r) noexcept {
  return terminated(r.client_id) && terminated(r.message) && terminated(r.planner_id) &&
         static_cast<std::uint32_t>(r.status) <= kMaxStatus &&
         static_cast<std::uint32_t>(r.method) <= kMaxMethod &&
         static_cast<std::uint32_t>(r.start_mode) <= kMaxMode &&
         static_cast<std::uint32_t>(r.goal_mode) <= kMaxMode &&
         (r.points._length == 0 || r.points._buffer != nullptr);
}

Key key_of(const Response& r) noexcept {
  Key key{};  // the text up to its NUL (terminated() holds), zeros after it
  std::memcpy(key.client_id, r.client_id, std::strlen(r.client_id));
  key.request_id = r.request_id;
  return key;
}

void write_key(const Key& key, cdr::Writer& out) noexcept {
  out.put_string(view(key.client_id));
  out.put(key.request_id);
}

/// The members in the IDL's order, as Cyclone writes them.
void write_response(const Response& r, cdr::Writer& out) noexcept {
  out.put_string(view(r.client_id));
  out.put(r.request_id);
  out.put(static_cast<std::uint32_t>(r.status));
  out.put_string(view(r.message));
  out.put_string(view(r.planner_id));
  out.put(static_cast<std::uint32_t>(r.method));
  out.put(static_cast<std::uint32_t>(r.start_mode));
  out.put(static_cast<std::uint32_t>(r.goal_mode));
  out.put(r.duration);
  out.put(r.planning_time);
  out.put(r.environment_version);
  out.put(r.points._length);
  if (r.points._length > 0) {
    out.align(alignof(double));
    out.put_bytes(r.points._buffer, sizeof(Point) * r.points._length);
  }
}

/// write_response bound to a sample, for encode().
auto response_writer(const void* sample) noexcept {
  return [&r = *static_cast<const Response*>(sample)](cdr::Writer& out) { write_response(r, out); };
}

template <class E>
bool get_enum(cdr::Reader& in, E& field, std::uint32_t max) noexcept {
  std::uint32_t value = 0;
  if (!in.get(value) || value > max) return false;
  field = static_cast<E>(value);
  return true;
}

bool read_key(cdr::Reader& in, Key& key) noexcept {
  return in.get_string(key.client_id) && in.get(key.request_id);
}

/// Checks a body and, with out, decodes it there: out's points buffer is reused when large enough
/// (and when it owns it), as Cyclone's reader does. Out is untouched when false.
bool read_response(cdr::Reader& in, Response* out) noexcept {
  Response head{};
  std::uint32_t count = 0;
  if (!in.get_string(head.client_id) || !in.get(head.request_id) ||
      !get_enum(in, head.status, kMaxStatus) || !in.get_string(head.message) ||
      !in.get_string(head.planner_id) || !get_enum(in, head.method, kMaxMethod) ||
      !get_enum(in, head.start_mode, kMaxMode) || !get_enum(in, head.goal_mode, kMaxMode) ||
      !in.get(head.duration) || !in.get(head.planning_time) || !in.get(head.environment_version)) {
    return false;
  }
  std::uint32_t delimiter = 0;  // XCDR2: a sequence of structs starts with its size in bytes
  if (in.layout().xcdr2 && (!in.get(delimiter) || delimiter > in.remaining())) return false;
  if (!in.get(count)) return false;
  if (count > 0 && !in.align(alignof(double))) return false;
  if (count > in.remaining() / sizeof(Point)) return false;
  const std::size_t bytes = sizeof(Point) * count;
  // XCDR2: the DHEADER counts the count and the points exactly, as Cyclone 0.10 requires.
  if (in.layout().xcdr2 && sizeof(std::uint32_t) + bytes != delimiter) return false;
  const std::byte* points = in.take(bytes);
  if (out == nullptr) return true;

  auto& sequence = out->points;
  if (count > sequence._maximum && !sequence._release) {  // not ours to grow: a buffer of its own
    sequence._buffer = nullptr;
    sequence._maximum = 0;
  }
  if (count > sequence._maximum) {
    auto* grown = static_cast<Point*>(dds_realloc(sequence._buffer, bytes));
    if (grown == nullptr) return false;
    sequence._buffer = grown;
    sequence._maximum = count;
    sequence._release = true;
  }
  head.points = sequence;
  head.points._length = count;
  *out = head;
  if (!in.layout().swapped) {
    if (bytes > 0) std::memcpy(out->points._buffer, points, bytes);
  } else {
    auto* values = reinterpret_cast<double*>(out->points._buffer);
    for (std::size_t i = 0; i < bytes / sizeof(double); ++i) {
      double value = 0.0;
      std::memcpy(&value, points + i * sizeof(double), sizeof value);
      values[i] = cdr::byteswap(value);
    }
  }
  return true;
}

// ---- the serdata -------------------------------------------------------------------------------
// One allocation: this header, then the serialized bytes (encapsulation header first). A serdata
// of kind SDK_KEY holds the key's CDR only; an untyped one (type null) is a key serdata too.

/// Freed serdata memory, kept for the next serdata. A reply of 16-72 KB freed to malloc goes back
/// to the kernel whenever the heap's top is trimmed, and the next one faults its pages in again
/// while it is copied: about 2.7 page faults per cached 72 KB call (perf), some 9 us each on this
/// guest. Lives as long as the process: Cyclone may free a serdata after static destructors have
/// run.
class BlockPool {
 public:
  static BlockPool& instance() noexcept {
    static auto* const pool = new BlockPool;
    return *pool;
  }
  /// At least size bytes, capacity set to what the block holds; null when memory runs out. A kept
  /// block serves a size between half its capacity and its capacity.
  void* get(std::size_t size, std::size_t& capacity) noexcept {
    if (size >= kSmallest) {
      std::scoped_lock lock(mutex_);
      Block* best = nullptr;
      for (std::size_t i = 0; i < count_; ++i) {
        const Block& block = blocks_[i];
        if (block.capacity >= size && block.capacity <= 2 * size &&
            (best == nullptr || block.capacity < best->capacity)) {
          best = &blocks_[i];
        }
      }
      if (best != nullptr) {
        void* memory = best->memory;
        capacity = best->capacity;
        *best = blocks_[--count_];
        return memory;
      }
    }
    capacity = size >= kSmallest ? (size + kPage - 1) / kPage * kPage : size;
    return std::malloc(capacity);
  }
  void put(void* memory, std::size_t capacity) noexcept {
    if (capacity >= kSmallest && capacity <= kLargest) {
      std::scoped_lock lock(mutex_);
      if (count_ < blocks_.size()) {
        blocks_[count_++] = {memory, capacity};
        return;
      }
    }
    std::free(memory);
  }

 private:
  static constexpr std::size_t kPage = 4096;
  static constexpr std::size_t kSmallest = kPage;  ///< smaller blocks are malloc's business
  static constexpr std::size_t kLargest = 4 * 1024 * 1024;  ///< a 58 000-point reply
  struct Block {
    void* memory = nullptr;
    std::size_t capacity = 0;
  };
  std::mutex mutex_;
  std::array<Block, 16> blocks_{};  ///< the first count_ are kept
  std::size_t count_ = 0;
};

struct Serdata {
  ddsi_serdata c;
  Key key;
  cdr::Layout layout;       ///< of the bytes held
  std::uint32_t size;       ///< bytes held, header included
  std::uint32_t body_size;  ///< of the CDR after the header, without the padding the header counts
  std::size_t capacity;     ///< bytes of the whole block, this header included (BlockPool)
  std::byte* bytes() noexcept { return reinterpret_cast<std::byte*>(this + 1); }
  const std::byte* bytes() const noexcept { return reinterpret_cast<const std::byte*>(this + 1); }
  cdr::Reader body() const noexcept { return {bytes() + kHeaderSize, body_size, layout}; }
};
static_assert(sizeof(Serdata) % alignof(double) == 0);

Serdata& serdata_of(ddsi_serdata* d) noexcept {
  return *reinterpret_cast<Serdata*>(d);
}
const Serdata& serdata_of(const ddsi_serdata* d) noexcept {
  return *reinterpret_cast<const Serdata*>(d);
}

/// Room for size bytes (rounded up to 4, zeroed there: Cyclone may copy whole words).
Serdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind, std::size_t size) noexcept {
  const std::size_t room = (size + 3) / 4 * 4;
  std::size_t capacity = 0;
  void* memory = BlockPool::instance().get(sizeof(Serdata) + room, capacity);
  if (memory == nullptr) return nullptr;
  auto* d = new (memory) Serdata{};
  ddsi_serdata_init(&d->c, type, kind);
  d->size = static_cast<std::uint32_t>(size);
  d->capacity = capacity;
  std::memset(d->bytes() + size, 0, room - size);
  return d;
}

void set_hash(Serdata& d, std::uint32_t basehash) noexcept {
  const std::uint32_t text = ddsrt_mh3(d.key.client_id, std::strlen(d.key.client_id), basehash);
  d.c.hash = ddsrt_mh3(&d.key.request_id, sizeof d.key.request_id, text);
}

/// Bytes (header included) that write() makes, XCDR1 in this host's byte order.
template <class Write>
std::size_t encoded_size(Write write) noexcept {
  cdr::Writer counter;
  write(counter);
  return kHeaderSize + counter.size();
}
template <class Write>
void encode(std::byte* bytes, Write write) noexcept {
  const std::byte header[kHeaderSize] = {std::byte{0}, std::byte{kLittleEndianHost ? 1 : 0},
                                         std::byte{0}, std::byte{0}};
  std::memcpy(bytes, header, kHeaderSize);
  cdr::Writer out(bytes + kHeaderSize, kNative);
  write(out);
}

/// A serdata written here.
template <class Write>
ddsi_serdata* written(const ddsi_sertype* type, ddsi_serdata_kind kind, const Key& key,
                      Write write) noexcept {
  Serdata* d = new_serdata(type, kind, encoded_size(write));
  if (d == nullptr) return nullptr;
  const CycloneCall call(d);
  encode(d->bytes(), write);
  d->key = key;
  d->layout = kNative;
  d->body_size = d->size - static_cast<std::uint32_t>(kHeaderSize);
  set_hash(*d, type->serdata_basehash);
  return &d->c;
}

/// Checks received bytes (copied into d) and takes the key; false when they are not CDR of a
/// PlanResponse (or of its key, for SDK_KEY).
bool take_received(Serdata& d) noexcept {
  const CycloneCall call(&d);
  const std::byte* bytes = d.bytes();
  bool ok = d.size >= kHeaderSize && bytes[0] == std::byte{0};
  if (ok) {
    const auto kind =
        std::to_integer<unsigned>(bytes[1]);  // CDR_BE 0, CDR_LE 1, CDR2_BE 6, CDR2_LE 7
    const bool little_endian = (kind & 1u) != 0;
    const std::uint32_t padding = std::to_integer<std::uint32_t>(bytes[3]) & 3u;
    ok = (kind <= 1 || kind == 6 || kind == 7) && padding <= d.size - kHeaderSize;
    d.layout = {little_endian != kLittleEndianHost, kind >= 6};
    d.body_size = ok ? d.size - static_cast<std::uint32_t>(kHeaderSize) - padding : 0;
  }
  if (ok) {
    cdr::Reader check = d.body();
    ok = d.c.kind == SDK_KEY || read_response(check, nullptr);
  }
  if (ok) {
    cdr::Reader key = d.body();
    ok = read_key(key, d.key);
  }
  if (ok) set_hash(d, d.c.type->serdata_basehash);
  return ok;
}

/// d when take_received accepts it, else null (d freed).
ddsi_serdata* received(Serdata* d) noexcept {
  if (take_received(*d)) return &d->c;
  ddsi_serdata_unref(&d->c);
  return nullptr;
}

bool eqkey(const ddsi_serdata* a, const ddsi_serdata* b) {
  const CycloneCall call_a(a), call_b(b);
  return serdata_of(a).key == serdata_of(b).key;
}

std::uint32_t get_size(const ddsi_serdata* d) {
  const CycloneCall call(d);
  return serdata_of(d).size;
}

ddsi_serdata* from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* fragchain,
                       size_t size) {
  if (size < kHeaderSize || size > UINT32_MAX / 2) return nullptr;
  Serdata* d = new_serdata(type, kind, size);
  if (d == nullptr) return nullptr;
  std::uint32_t offset = 0;  // fragments may overlap: copy what each adds
  for (const nn_rdata* fragment = fragchain; fragment != nullptr; fragment = fragment->nextfrag) {
    if (fragment->maxp1 > offset) {
      const unsigned char* payload =
          NN_RMSG_PAYLOADOFF(fragment->rmsg, NN_RDATA_PAYLOAD_OFF(fragment));
      std::memcpy(d->bytes() + offset, payload + offset - fragment->min, fragment->maxp1 - offset);
      offset = fragment->maxp1;
    }
  }
  return received(d);
}

ddsi_serdata* from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind,
                           ddsrt_msg_iovlen_t niov, const ddsrt_iovec_t* iov, size_t size) {
  if (size < kHeaderSize || size > UINT32_MAX / 2) return nullptr;
  Serdata* d = new_serdata(type, kind, size);
  if (d == nullptr) return nullptr;
  std::size_t offset = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && offset < size; ++i) {
    const std::size_t length = std::min<std::size_t>(iov[i].iov_len, size - offset);
    std::memcpy(d->bytes() + offset, iov[i].iov_base, length);
    offset += length;
  }
  if (offset < size) {
    ddsi_serdata_unref(&d->c);
    return nullptr;
  }
  return received(d);
}

/// A key hash is an MD5 of the key for this type (its key may exceed 16 bytes): not reversible.
ddsi_serdata* from_keyhash(const ddsi_sertype*, const ddsi_keyhash*) {
  return nullptr;
}

ddsi_serdata* from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  const auto& r = *static_cast<const Response*>(sample);
  if (!terminated(r.client_id)) return nullptr;
  const Key key = key_of(r);
  switch (kind) {
    case SDK_DATA:
      if (!writable(r)) return nullptr;
      return written(type, kind, key, response_writer(sample));
    case SDK_KEY:
      return written(type, kind, key, [&](cdr::Writer& out) { write_key(key, out); });
    case SDK_EMPTY:
      return written(type, kind, key, [](cdr::Writer&) {});
  }
  return nullptr;
}

void to_ser(const ddsi_serdata* d, size_t offset, size_t size, void* buffer) {
  const CycloneCall call(d);
  std::memcpy(buffer, serdata_of(d).bytes() + offset, size);
}

ddsi_serdata* to_ser_ref(const ddsi_serdata* d, size_t offset, size_t size, ddsrt_iovec_t* ref) {
  const CycloneCall call(d);
  ref->iov_base = const_cast<std::byte*>(serdata_of(d).bytes() + offset);
  ref->iov_len = static_cast<ddsrt_iov_len_t>(size);
  return ddsi_serdata_ref(d);
}

void to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) {
  ddsi_serdata_unref(d);
}

void set_key(const Key& key, void* sample) {
  auto& r = *static_cast<Response*>(sample);
  std::memcpy(r.client_id, key.client_id, sizeof r.client_id);
  r.request_id = key.request_id;
}

bool to_sample(const ddsi_serdata* d, void* sample, void** bufptr, void*) {
  if (bufptr != nullptr) return false;  // Cyclone passes none (and does not support it either)
  const CycloneCall call(d);
  const Serdata& s = serdata_of(d);
  if (s.c.kind == SDK_KEY) {
    set_key(s.key, sample);
    return true;
  }
  cdr::Reader body = s.body();
  return read_response(body, static_cast<Response*>(sample));
}

ddsi_serdata* to_untyped(const ddsi_serdata* d) {
  const CycloneCall call(d);
  const Serdata& s = serdata_of(d);
  ddsi_serdata* key =
      written(s.c.type, SDK_KEY, s.key, [&](cdr::Writer& out) { write_key(s.key, out); });
  if (key == nullptr) return nullptr;
  key->type = nullptr;
  key->hash = s.c.hash;
  key->timestamp.v = INT64_MIN;
  handed_to_cyclone(key);  // with the fields set after written() handed it over
  return key;
}

bool untyped_to_sample(const ddsi_sertype*, const ddsi_serdata* d, void* sample, void** bufptr,
                       void*) {
  if (bufptr != nullptr) return false;
  const CycloneCall call(d);
  set_key(serdata_of(d).key, sample);

  return true;
}

void free_serdata(ddsi_serdata* d) {
  taken_from_cyclone(d);
  BlockPool::instance().put(&serdata_of(d), serdata_of(d).capacity);
}

size_t print(const ddsi_sertype*, const ddsi_serdata* d, char* buffer, size_t size) {
  const CycloneCall call(d);
  const Serdata& s = serdata_of(d);
  const int n =
      std::snprintf(buffer, size, "{client_id=\"%s\",request_id=%" PRIu64 "} (%" PRIu32 " bytes)",
                    s.key.client_id, s.key.request_id, s.size);
  return n < 0 ? 0 : std::min(static_cast<size_t>(n), size > 0 ? size - 1 : 0);
}

/// The key in big-endian CDR of the serdata's version, hashed with MD5 (XTypes 7.6.8): the key's
/// maximum size exceeds 16 bytes, so the hash is always MD5.
void get_keyhash(const ddsi_serdata* d, ddsi_keyhash* buffer, bool) {
  const CycloneCall call(d);
  const Serdata& s = serdata_of(d);
  const cdr::Layout big_endian{kLittleEndianHost, s.layout.xcdr2};
  std::byte key[sizeof(std::uint32_t) + sizeof s.key.client_id + 8 + sizeof s.key.request_id];
  cdr::Writer out(key, big_endian);
  write_key(s.key, out);
  ddsrt_md5_state_t md5;
  ddsrt_md5_init(&md5);
  ddsrt_md5_append(&md5, reinterpret_cast<const ddsrt_md5_byte_t*>(key),
                   static_cast<unsigned>(out.size()));
  ddsrt_md5_finish(&md5, reinterpret_cast<ddsrt_md5_byte_t*>(buffer->value));
}

const ddsi_serdata_ops kSerdataOps{
    .eqkey = eqkey,
    .get_size = get_size,
    .from_ser = from_ser,
    .from_ser_iov = from_ser_iov,
    .from_keyhash = from_keyhash,
    .from_sample = from_sample,
    .to_ser = to_ser,
    .to_ser_ref = to_ser_ref,
    .to_ser_unref = to_ser_unref,
    .to_sample = to_sample,
    .to_untyped = to_untyped,
    .untyped_to_sample = untyped_to_sample,
    .free = free_serdata,
    .print = print,
    .get_keyhash = get_keyhash,
#ifdef DDS_HAS_SHM  // Debian's Cyclone has iceoryx support, unused here (no SharedMemory config)
    .get_sample_size = nullptr,
    .from_iox_buffer = nullptr,
#endif
};

// ---- the sertype: samples as idlc lays them out ------------------------------------------------

void free_sertype(ddsi_sertype* type) {
  ddsi_sertype_fini(type);
  delete type;
}

void zero_samples(const ddsi_sertype*, void* samples, size_t count) {
  std::memset(samples, 0, sizeof(Response) * count);
}

void realloc_samples(void** pointers, const ddsi_sertype*, void* old, size_t old_count,
                     size_t count) {
  auto* samples =
      static_cast<Response*>(old_count == count ? old : dds_realloc(old, sizeof(Response) * count));
  if (samples != nullptr && count > old_count) {
    std::memset(static_cast<void*>(samples + old_count), 0, sizeof(Response) * (count - old_count));
  }
  for (size_t i = 0; i < count; ++i) pointers[i] = samples + i;
}

void free_samples(const ddsi_sertype*, void** pointers, size_t count, dds_free_op_t op) {
  if (count == 0) return;
  if ((op & DDS_FREE_CONTENTS_BIT) != 0) {
    for (size_t i = 0; i < count; ++i)
      dds_sample_free(pointers[i], &fivebar_PlanResponse_desc, DDS_FREE_CONTENTS);
  }
  if ((op & DDS_FREE_ALL_BIT) != 0) dds_free(pointers[0]);  // one array (realloc_samples)
}

bool equal(const ddsi_sertype*, const ddsi_sertype*) {
  return true;  // same name and operations: nothing else differs
}

std::uint32_t hash(const ddsi_sertype*) {
  return 0;
}

size_t get_serialized_size(const ddsi_sertype*, const void* sample) {
  return encoded_size(response_writer(sample));
}

bool serialize_into(const ddsi_sertype*, const void* sample, void* buffer, size_t size) {
  if (!writable(*static_cast<const Response*>(sample)) ||
      encoded_size(response_writer(sample)) > size)
    return false;
  encode(static_cast<std::byte*>(buffer), response_writer(sample));
  return true;
}

const ddsi_sertype_ops kSertypeOps{
    .version = ddsi_sertype_v0,
    .arg = nullptr,
    .free = free_sertype,
    .zero_samples = zero_samples,
    .realloc_samples = realloc_samples,
    .free_samples = free_samples,
    .equal = equal,
    .hash = hash,
    .type_id = nullptr,  // no type information: matched by type name, as a Fast DDS peer is
    .type_map = nullptr,
    .type_info = nullptr,
    .derive_sertype = nullptr,  // writes XCDR1 whatever the data representation asked
    .get_serialized_size = get_serialized_size,
    .serialize_into = serialize_into,
};

}  // namespace

ddsi_sertype* new_plan_response_sertype() noexcept {
  auto* type = new (std::nothrow) ddsi_sertype{};
  if (type != nullptr)
    ddsi_sertype_init(type, fivebar_PlanResponse_desc.m_typename, &kSertypeOps, &kSerdataOps,
                      false);
  return type;
}

dds_entity_t create_plan_response_topic(dds_entity_t participant, const char* name) noexcept {
  ddsi_sertype* type = new_plan_response_sertype();
  if (type == nullptr) return DDS_RETCODE_OUT_OF_RESOURCES;
  const dds_entity_t topic =
      dds_create_topic_sertype(participant, name, &type, nullptr, nullptr, nullptr);
  if (topic < 0) ddsi_sertype_unref(type);  // not registered: freed here
  return topic;
}

}  // namespace fivebar::dds
