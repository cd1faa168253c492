#pragma once

// A serdata of our own, for a type whose CDR is mostly a sequence of fixed-layout structs (the 9
// doubles of a TrajectoryPoint: the same bytes in memory and in XCDR1). Such a sequence is copied
// in one block where Cyclone's generic CDR writes, checks and reads it field by field. One serdata
// serves every such type, as cyclonedds-cxx has one for every type (ddscxx_serdata<T>); what a
// type adds is a codec (SampleCodec below). The bytes on the wire are the same as Cyclone's (XCDR1
// in this host's byte order); XCDR2 and the other byte order are read too.
//
// One allocation per serdata: its header, then the serialized bytes (encapsulation header first).
// A serdata of kind SDK_KEY holds the key's CDR only; an untyped one (type null) is a key serdata.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsrt/md5.h>
#include <dds/ddsrt/mh3.h>

#include <algorithm>
#include <bit>
#include <cinttypes>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>
#include <type_traits>

#include "fivebar/dds/cdr.hpp"
#include "fivebar/dds/thread_sanitizer.hpp"

struct nn_rdata;

namespace fivebar::dds {

/// What a type gives the fast serdata: its sample type and descriptor; kMaxKeySize, the bytes of
/// its key's CDR at most; key_of (false: no key Cyclone would write); writable (what Cyclone's
/// writer accepts); write and read, its members in the IDL's order (read checks only, given null,
/// and leaves out untouched when false); write_key, read_key, set_key and print_key. Key holds the
/// key members zero-filled (so that its bytes compare and hash it) and is trivially copyable. A
/// codec may also give `std::uint32_t hash(const Key&, std::uint32_t basehash)`, equal for equal
/// keys.
template <class C>
concept SampleCodec = std::has_unique_object_representations_v<typename C::Key> &&
    requires(const typename C::Sample& sample, typename C::Sample& out, const typename C::Key& key,
             typename C::Key& key_out, cdr::Writer& writer, cdr::Reader& reader, char* text) {
  { C::descriptor } -> std::convertible_to<const dds_topic_descriptor_t*>;
  { C::kMaxKeySize } -> std::convertible_to<std::size_t>;
  { C::key_of(sample, key_out) } -> std::same_as<bool>;
  { C::writable(sample) } -> std::same_as<bool>;
  C::write(sample, writer);
  { C::read(reader, &out) } -> std::same_as<bool>;
  C::write_key(key, writer);
  { C::read_key(reader, key_out) } -> std::same_as<bool>;
  C::set_key(key, out);
  { C::print_key(key, text, std::size_t{}) } -> std::same_as<int>;
};

// ---- a sequence of fixed-layout structs (doubles only: no padding in XCDR1 or XCDR2) ------------

/// Writes a sequence's length and its elements in one block.
template <class Sequence>
void put_fixed_sequence(cdr::Writer& out, const Sequence& sequence) noexcept {
  using Element = std::remove_pointer_t<decltype(sequence._buffer)>;
  static_assert(std::is_trivially_copyable_v<Element> && sizeof(Element) % sizeof(double) == 0);
  out.put(sequence._length);
  if (sequence._length > 0) {
    out.align(alignof(double));
    out.put_bytes(sequence._buffer, sizeof(Element) * sequence._length);
  }
}

/// A sequence of Element found (and checked) in a body; copy_to() decodes it.
template <class Element>
class FixedSequence {
  static_assert(std::is_trivially_copyable_v<Element> && sizeof(Element) % sizeof(double) == 0);

 public:
  /// False when the bytes do not hold such a sequence.
  bool read(cdr::Reader& in) noexcept {
    swapped_ = in.layout().swapped;
    std::uint32_t delimiter = 0;  // XCDR2: a sequence of structs starts with its size in bytes
    if (in.layout().xcdr2 && (!in.get(delimiter) || delimiter > in.remaining())) return false;
    if (!in.get(count_)) return false;
    if (count_ > 0 && !in.align(alignof(double))) return false;
    if (count_ > in.remaining() / sizeof(Element)) return false;
    // XCDR2: the DHEADER counts the count and the elements exactly, as Cyclone 0.10 requires.
    if (in.layout().xcdr2 && sizeof(std::uint32_t) + bytes() != delimiter) return false;
    data_ = in.take(bytes());
    return true;
  }
  /// Into sequence, whose buffer is reused when large enough (and when it owns it), as Cyclone's
  /// reader does; false (sequence untouched) when memory runs out.
  template <class Sequence>
  bool copy_to(Sequence& sequence) const noexcept {
    if (count_ > sequence._maximum) {
      // not ours to grow: a buffer of its own
      Element* old = sequence._release ? sequence._buffer : nullptr;
      auto* grown = static_cast<Element*>(dds_realloc(old, bytes()));
      if (grown == nullptr) return false;
      sequence._buffer = grown;
      sequence._maximum = count_;
      sequence._release = true;
    }
    sequence._length = count_;
    if (!swapped_) {
      if (bytes() > 0) std::memcpy(sequence._buffer, data_, bytes());
    } else {
      auto* values = reinterpret_cast<double*>(sequence._buffer);
      for (std::size_t i = 0; i < bytes() / sizeof(double); ++i) {
        double value = 0.0;
        std::memcpy(&value, data_ + i * sizeof(double), sizeof value);
        values[i] = cdr::byteswap(value);
      }
    }
    return true;
  }

 private:
  std::size_t bytes() const noexcept { return sizeof(Element) * count_; }
  const std::byte* data_ = nullptr;
  std::uint32_t count_ = 0;
  bool swapped_ = false;
};

namespace fast_serdata {

inline constexpr std::size_t kHeaderSize = 4;  // encapsulation: kind (2 bytes, BE), options (2)
inline constexpr bool kLittleEndianHost = std::endian::native == std::endian::little;
inline constexpr cdr::Layout kNative{};  // what we write: XCDR1 in this host's byte order

/// What every fast serdata starts with (the codec's key follows, then the bytes).
struct Head {
  ddsi_serdata c;
  cdr::Layout layout;       ///< of the bytes held
  std::uint32_t size;       ///< bytes held, header included
  std::uint32_t body_size;  ///< of the CDR after the header, without the padding the header counts
  std::size_t capacity;     ///< bytes of the whole block (block_pool)
};

/// At least size bytes, capacity set to what the block holds; null when memory runs out. Freed
/// blocks of 4 KB to 4 MB are kept for the next serdata: a reply of 16-72 KB freed to malloc goes
/// back to the kernel whenever the heap's top is trimmed, and the next one faults its pages in
/// again while it is copied (about 2.7 page faults per cached 72 KB call, perf, some 9 us each on
/// this guest). The pool lives as long as the process: Cyclone may free a serdata after static
/// destructors have run.
void* get_block(std::size_t size, std::size_t& capacity) noexcept;
void put_block(void* memory, std::size_t capacity) noexcept;

/// Copies the fragments of a received message (they may overlap) into bytes.
void copy_fragments(const nn_rdata* fragchain, std::byte* bytes) noexcept;
/// Copies size bytes of iov into bytes; false when iov holds fewer.
bool copy_iov(ddsrt_msg_iovlen_t niov, const ddsrt_iovec_t* iov, std::size_t size,
              std::byte* bytes) noexcept;
/// Reads the encapsulation header of the bytes held (layout, body_size); false when it is not
/// plain CDR (XCDR1 or XCDR2, either byte order).
bool read_header(Head& head, const std::byte* bytes) noexcept;
/// Writes the encapsulation header of XCDR1 in this host's byte order.
void write_header(std::byte* bytes) noexcept;

/// The serdata of the type of codec C.
template <SampleCodec C>
struct Serdata {
  using Key = typename C::Key;
  Head head;
  Key key;
  std::byte* bytes() noexcept { return reinterpret_cast<std::byte*>(this + 1); }
  const std::byte* bytes() const noexcept { return reinterpret_cast<const std::byte*>(this + 1); }
  cdr::Reader body() const noexcept { return {bytes() + kHeaderSize, head.body_size, head.layout}; }
  static_assert(alignof(Key) <= alignof(double));

  static Serdata& of(ddsi_serdata* d) noexcept { return *reinterpret_cast<Serdata*>(d); }
  static const Serdata& of(const ddsi_serdata* d) noexcept {
    return *reinterpret_cast<const Serdata*>(d);
  }

  /// Room for size bytes (rounded up to 4, zeroed there: Cyclone may copy whole words).
  static Serdata* make(const ddsi_sertype* type, ddsi_serdata_kind kind,
                       std::size_t size) noexcept {
    static_assert(sizeof(Serdata) % alignof(double) == 0, "the bytes start 8-aligned");
    const std::size_t room = (size + 3) / 4 * 4;
    std::size_t capacity = 0;
    void* memory = get_block(sizeof(Serdata) + room, capacity);
    if (memory == nullptr) return nullptr;
    auto* d = new (memory) Serdata{};
    ddsi_serdata_init(&d->head.c, type, kind);
    d->head.size = static_cast<std::uint32_t>(size);
    d->head.capacity = capacity;
    std::memset(d->bytes() + size, 0, room - size);
    return d;
  }

  /// The codec's hash of the key when it has one (cheaper than hashing all of a long key's zeros),
  /// else a hash of the key's bytes.
  void set_hash(std::uint32_t basehash) noexcept {
    if constexpr (requires { C::hash(key, basehash); }) {
      head.c.hash = C::hash(key, basehash);
    } else {
      head.c.hash = ddsrt_mh3(&key, sizeof key, basehash);
    }
  }

  /// Bytes (header included) that write() makes, XCDR1 in this host's byte order.
  template <class Write>
  static std::size_t encoded_size(Write write) noexcept {
    cdr::Writer counter;
    write(counter);
    return kHeaderSize + counter.size();
  }
  template <class Write>
  static void encode(std::byte* bytes, Write write) noexcept {
    write_header(bytes);
    cdr::Writer out(bytes + kHeaderSize, kNative);
    write(out);
  }

  /// A serdata written here.
  template <class Write>
  static ddsi_serdata* written(const ddsi_sertype* type, ddsi_serdata_kind kind, const Key& key,
                               Write write) noexcept {
    Serdata* d = make(type, kind, encoded_size(write));
    if (d == nullptr) return nullptr;
    const CycloneCall call(d);
    encode(d->bytes(), write);
    d->key = key;
    d->head.layout = kNative;
    d->head.body_size = d->head.size - static_cast<std::uint32_t>(kHeaderSize);
    d->set_hash(type->serdata_basehash);
    return &d->head.c;
  }
  static ddsi_serdata* written_key(const ddsi_sertype* type, const Key& key) noexcept {
    return written(type, SDK_KEY, key, [&](cdr::Writer& out) { C::write_key(key, out); });
  }
  static auto sample_writer(const void* sample) noexcept {
    return [&s = *static_cast<const typename C::Sample*>(sample)](cdr::Writer& out) {
      C::write(s, out);
    };
  }

  /// Checks received bytes (copied into the serdata) and takes the key; false when they are not
  /// CDR of the type (or of its key, for SDK_KEY).
  bool take_received() noexcept {
    const CycloneCall call(this);
    taken_from_cyclone(head.c.type);
    bool ok = read_header(head, bytes());
    if (ok) {
      cdr::Reader check = body();
      ok = head.c.kind == SDK_KEY || C::read(check, nullptr);
    }
    if (ok) {
      cdr::Reader key_reader = body();
      ok = C::read_key(key_reader, key);
    }
    if (ok) set_hash(head.c.type->serdata_basehash);
    return ok;
  }
  /// d when take_received accepts it, else null (d freed).
  static ddsi_serdata* received(Serdata* d) noexcept {
    if (d->take_received()) return &d->head.c;
    ddsi_serdata_unref(&d->head.c);
    return nullptr;
  }
};

// ---- the serdata operations --------------------------------------------------------------------

template <SampleCodec C>
struct SerdataOps {
  using S = Serdata<C>;

  static bool eqkey(const ddsi_serdata* a, const ddsi_serdata* b) {
    const CycloneCall call_a(a), call_b(b);
    return std::memcmp(&S::of(a).key, &S::of(b).key, sizeof(typename C::Key)) == 0;
  }
  static std::uint32_t get_size(const ddsi_serdata* d) {
    const CycloneCall call(d);
    return S::of(d).head.size;
  }
  static ddsi_serdata* from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind,
                                const nn_rdata* fragchain, size_t size) {
    if (size < kHeaderSize || size > UINT32_MAX / 2) return nullptr;
    S* d = S::make(type, kind, size);
    if (d == nullptr) return nullptr;
    copy_fragments(fragchain, d->bytes());
    return S::received(d);
  }
  static ddsi_serdata* from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind,
                                    ddsrt_msg_iovlen_t niov, const ddsrt_iovec_t* iov,
                                    size_t size) {
    if (size < kHeaderSize || size > UINT32_MAX / 2) return nullptr;
    S* d = S::make(type, kind, size);
    if (d == nullptr) return nullptr;
    if (!copy_iov(niov, iov, size, d->bytes())) {
      ddsi_serdata_unref(&d->head.c);
      return nullptr;
    }
    return S::received(d);
  }
  /// A key hash is an MD5 of a key longer than 16 bytes: not reversible.
  static ddsi_serdata* from_keyhash(const ddsi_sertype*, const ddsi_keyhash*) { return nullptr; }
  static ddsi_serdata* from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind,
                                   const void* sample) {
    const auto& s = *static_cast<const typename C::Sample*>(sample);
    typename C::Key key{};
    if (!C::key_of(s, key)) return nullptr;
    switch (kind) {
      case SDK_DATA:
        if (!C::writable(s)) return nullptr;
        return S::written(type, kind, key, S::sample_writer(sample));
      case SDK_KEY:
        return S::written_key(type, key);
      case SDK_EMPTY:
        return S::written(type, kind, key, [](cdr::Writer&) {});
    }
    return nullptr;
  }
  // Cyclone's transmit buffers (buffer, ref) pass from thread to thread under its own locks.
  static void to_ser(const ddsi_serdata* d, size_t offset, size_t size, void* buffer) {
    const CycloneCall call(d), into(buffer);
    std::memcpy(buffer, S::of(d).bytes() + offset, size);
  }
  static ddsi_serdata* to_ser_ref(const ddsi_serdata* d, size_t offset, size_t size,
                                  ddsrt_iovec_t* ref) {
    const CycloneCall call(d), into(ref);
    ref->iov_base = const_cast<std::byte*>(S::of(d).bytes() + offset);
    ref->iov_len = static_cast<ddsrt_iov_len_t>(size);
    return ddsi_serdata_ref(d);
  }
  static void to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) {
    taken_from_cyclone(d);  // no handing back: the unref may free d
    ddsi_serdata_unref(d);
  }
  static bool to_sample(const ddsi_serdata* d, void* sample, void** bufptr, void*) {
    if (bufptr != nullptr) return false;  // Cyclone passes none (and does not support it either)
    const CycloneCall call(d);
    const S& s = S::of(d);
    auto& out = *static_cast<typename C::Sample*>(sample);
    if (s.head.c.kind == SDK_KEY) {
      C::set_key(s.key, out);
      return true;
    }
    cdr::Reader body = s.body();
    return C::read(body, &out);
  }
  static ddsi_serdata* to_untyped(const ddsi_serdata* d) {
    const CycloneCall call(d);
    const S& s = S::of(d);
    ddsi_serdata* key = S::written_key(s.head.c.type, s.key);
    if (key == nullptr) return nullptr;
    key->type = nullptr;
    key->hash = s.head.c.hash;
    key->timestamp.v = INT64_MIN;
    handed_to_cyclone(key);  // with the fields set after written() handed it over
    return key;
  }
  static bool untyped_to_sample(const ddsi_sertype*, const ddsi_serdata* d, void* sample,
                                void** bufptr, void*) {
    if (bufptr != nullptr) return false;
    const CycloneCall call(d);
    C::set_key(S::of(d).key, *static_cast<typename C::Sample*>(sample));
    return true;
  }
  static void free_serdata(ddsi_serdata* d) {
    taken_from_cyclone(d);
    taken_from_cyclone(&d->refc);  // the last unref: after every other thread's atomic one
    put_block(&S::of(d), S::of(d).head.capacity);
  }
  static size_t print(const ddsi_sertype*, const ddsi_serdata* d, char* buffer, size_t size) {
    const CycloneCall call(d);
    const S& s = S::of(d);
    int n = C::print_key(s.key, buffer, size);
    if (n >= 0 && static_cast<size_t>(n) < size) {
      const int more = std::snprintf(buffer + n, size - static_cast<size_t>(n),
                                     " (%" PRIu32 " bytes)", s.head.size);
      n = more < 0 ? more : n + more;
    }
    return n < 0 ? 0 : std::min(static_cast<size_t>(n), size > 0 ? size - 1 : 0);
  }
  /// The key in big-endian CDR of the serdata's version, hashed with MD5 (XTypes 7.6.8): the key's
  /// maximum size exceeds 16 bytes, so the hash is always MD5.
  static void get_keyhash(const ddsi_serdata* d, ddsi_keyhash* buffer, bool) {
    static_assert(C::kMaxKeySize > 16, "a key of 16 bytes or less is its own key hash");
    const CycloneCall call(d);
    const S& s = S::of(d);
    const cdr::Layout big_endian{kLittleEndianHost, s.head.layout.xcdr2};
    std::byte key[C::kMaxKeySize];
    cdr::Writer out(key, big_endian);
    C::write_key(s.key, out);
    ddsrt_md5_state_t md5;
    ddsrt_md5_init(&md5);
    ddsrt_md5_append(&md5, reinterpret_cast<const ddsrt_md5_byte_t*>(key),
                     static_cast<unsigned>(out.size()));
    ddsrt_md5_finish(&md5, reinterpret_cast<ddsrt_md5_byte_t*>(buffer->value));
  }

  static constexpr ddsi_serdata_ops kOps{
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
};

// ---- the sertype: samples as idlc lays them out ------------------------------------------------

void free_sertype(ddsi_sertype* type);
/// Frees samples of descriptor's type, allocated as one array (realloc_samples).
void free_samples(const dds_topic_descriptor_t& descriptor, void** pointers, size_t count,
                  dds_free_op_t op) noexcept;
void realloc_samples(void** pointers, std::size_t sample_size, void* old, size_t old_count,
                     size_t count) noexcept;

template <SampleCodec C>
struct SertypeOps {
  using Sample = typename C::Sample;
  using S = Serdata<C>;

  static void zero_samples(const ddsi_sertype*, void* samples, size_t count) {
    std::memset(samples, 0, sizeof(Sample) * count);
  }
  static void realloc_array(void** pointers, const ddsi_sertype*, void* old, size_t old_count,
                            size_t count) {
    realloc_samples(pointers, sizeof(Sample), old, old_count, count);
  }
  static void free_array(const ddsi_sertype*, void** pointers, size_t count, dds_free_op_t op) {
    free_samples(*C::descriptor, pointers, count, op);
  }
  static bool equal(const ddsi_sertype*, const ddsi_sertype*) {
    return true;  // same name and operations: nothing else differs
  }
  static std::uint32_t hash(const ddsi_sertype*) { return 0; }
  static size_t get_serialized_size(const ddsi_sertype*, const void* sample) {
    return S::encoded_size(S::sample_writer(sample));
  }
  static bool serialize_into(const ddsi_sertype*, const void* sample, void* buffer, size_t size) {
    if (!C::writable(*static_cast<const Sample*>(sample)) ||
        S::encoded_size(S::sample_writer(sample)) > size)
      return false;
    S::encode(static_cast<std::byte*>(buffer), S::sample_writer(sample));
    return true;
  }

  static constexpr ddsi_sertype_ops kOps{
      .version = ddsi_sertype_v0,
      .arg = nullptr,
      .free = free_sertype,
      .zero_samples = zero_samples,
      .realloc_samples = realloc_array,
      .free_samples = free_array,
      .equal = equal,
      .hash = hash,
      .type_id = nullptr,  // no type information: matched by type name, as a Fast DDS peer is
      .type_map = nullptr,
      .type_info = nullptr,
      .derive_sertype = nullptr,  // writes XCDR1 whatever the data representation asked
      .get_serialized_size = get_serialized_size,
      .serialize_into = serialize_into,
  };
};

/// A new, unregistered sertype of ops (one reference, ddsi_sertype_unref frees it); null when out
/// of memory.
ddsi_sertype* new_sertype(const char* type_name, const ddsi_sertype_ops* ops,
                          const ddsi_serdata_ops* serdata_ops) noexcept;
/// Creates a topic of a sertype made by new_sertype; a negative DDS_RETCODE on failure (type
/// freed).
dds_entity_t create_topic(dds_entity_t participant, const char* name, ddsi_sertype* type) noexcept;

}  // namespace fast_serdata

/// A new, unregistered sertype of the type of codec C (one reference, ddsi_sertype_unref frees
/// it); null when out of memory. For tests and benchmarks of the serdata; topics are made with
/// create_fast_topic.
template <SampleCodec C>
ddsi_sertype* new_fast_sertype() noexcept {
  return fast_serdata::new_sertype(C::descriptor->m_typename, &fast_serdata::SertypeOps<C>::kOps,
                                   &fast_serdata::SerdataOps<C>::kOps);
}

/// Creates a topic of the type of codec C with the fast serdata; a negative DDS_RETCODE on failure.
template <SampleCodec C>
dds_entity_t create_fast_topic(dds_entity_t participant, const char* name) noexcept {
  return fast_serdata::create_topic(participant, name, new_fast_sertype<C>());
}

}  // namespace fivebar::dds
