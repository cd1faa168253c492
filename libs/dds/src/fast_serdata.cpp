#include "fivebar/dds/fast_serdata.hpp"

#include <dds/ddsi/q_radmin.h>

#include <array>
#include <cstdlib>
#include <mutex>

namespace fivebar::dds::fast_serdata {
namespace {

/// Freed serdata memory, kept for the next serdata (get_block).
class BlockPool {
 public:
  static BlockPool& instance() noexcept {
    static auto* const pool = new BlockPool;  // never destroyed: Cyclone may free serdata later
    return *pool;
  }
  /// A kept block serves a size between half its capacity and its capacity.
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
  static constexpr std::size_t kLargest = 4 * 1024 * 1024;  ///< a 58 000-point plan reply
  struct Block {
    void* memory = nullptr;
    std::size_t capacity = 0;
  };
  std::mutex mutex_;
  std::array<Block, 16> blocks_{};  ///< the first count_ are kept
  std::size_t count_ = 0;
};

}  // namespace

void* get_block(std::size_t size, std::size_t& capacity) noexcept {
  return BlockPool::instance().get(size, capacity);
}

void put_block(void* memory, std::size_t capacity) noexcept {
  BlockPool::instance().put(memory, capacity);
}

void copy_fragments(const nn_rdata* fragchain, std::byte* bytes) noexcept {
  std::uint32_t offset = 0;  // fragments may overlap: copy what each adds
  for (const nn_rdata* fragment = fragchain; fragment != nullptr; fragment = fragment->nextfrag) {
    if (fragment->maxp1 > offset) {
      const unsigned char* payload =
          NN_RMSG_PAYLOADOFF(fragment->rmsg, NN_RDATA_PAYLOAD_OFF(fragment));
      std::memcpy(bytes + offset, payload + offset - fragment->min, fragment->maxp1 - offset);
      offset = fragment->maxp1;
    }
  }
}

bool copy_iov(ddsrt_msg_iovlen_t niov, const ddsrt_iovec_t* iov, std::size_t size,
              std::byte* bytes) noexcept {
  std::size_t offset = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && offset < size; ++i) {
    const std::size_t length = std::min<std::size_t>(iov[i].iov_len, size - offset);
    std::memcpy(bytes + offset, iov[i].iov_base, length);
    offset += length;
  }
  return offset == size;
}

bool read_header(Head& head, const std::byte* bytes) noexcept {
  if (head.size < kHeaderSize || bytes[0] != std::byte{0}) return false;
  // CDR_BE 0, CDR_LE 1, CDR2_BE 6, CDR2_LE 7
  const auto kind = std::to_integer<unsigned>(bytes[1]);
  const bool little_endian = (kind & 1u) != 0;
  const std::uint32_t padding = std::to_integer<std::uint32_t>(bytes[3]) & 3u;
  const bool ok = (kind <= 1 || kind == 6 || kind == 7) && padding <= head.size - kHeaderSize;
  head.layout = {little_endian != kLittleEndianHost, kind >= 6};
  head.body_size = ok ? head.size - static_cast<std::uint32_t>(kHeaderSize) - padding : 0;
  return ok;
}

void write_header(std::byte* bytes) noexcept {
  const std::byte header[kHeaderSize] = {std::byte{0}, std::byte{kLittleEndianHost ? 1 : 0},
                                         std::byte{0}, std::byte{0}};
  std::memcpy(bytes, header, kHeaderSize);
}

void free_sertype(ddsi_sertype* type) {
  ddsi_sertype_fini(type);
  delete type;
}

void realloc_samples(void** pointers, std::size_t sample_size, void* old, size_t old_count,
                     size_t count) noexcept {
  auto* samples =
      static_cast<std::byte*>(old_count == count ? old : dds_realloc(old, sample_size * count));
  if (samples != nullptr && count > old_count) {
    std::memset(samples + sample_size * old_count, 0, sample_size * (count - old_count));
  }
  for (size_t i = 0; i < count; ++i) pointers[i] = samples + sample_size * i;
}

void free_samples(const dds_topic_descriptor_t& descriptor, void** pointers, size_t count,
                  dds_free_op_t op) noexcept {
  if (count == 0) return;
  if ((op & DDS_FREE_CONTENTS_BIT) != 0) {
    for (size_t i = 0; i < count; ++i) dds_sample_free(pointers[i], &descriptor, DDS_FREE_CONTENTS);
  }
  if ((op & DDS_FREE_ALL_BIT) != 0) dds_free(pointers[0]);  // one array (realloc_samples)
}

ddsi_sertype* new_sertype(const char* type_name, const ddsi_sertype_ops* ops,
                          const ddsi_serdata_ops* serdata_ops) noexcept {
  auto* type = new (std::nothrow) ddsi_sertype{};
  if (type != nullptr) {
    ddsi_sertype_init(type, type_name, ops, serdata_ops, false);
    handed_to_cyclone(type);  // its receive threads read serdata_basehash
  }
  return type;
}

dds_entity_t create_topic(dds_entity_t participant, const char* name, ddsi_sertype* type) noexcept {
  if (type == nullptr) return DDS_RETCODE_OUT_OF_RESOURCES;
  const dds_entity_t topic =
      dds_create_topic_sertype(participant, name, &type, nullptr, nullptr, nullptr);
  if (topic < 0) ddsi_sertype_unref(type);  // not registered: freed here
  return topic;
}

}  // namespace fivebar::dds::fast_serdata
