#pragma once

// A cursor over the body of plain CDR (the encoding of final types, after the 4-byte
// encapsulation header), for the types whose serdata we own (fast_serdata.hpp). Offsets and
// alignment count from the start of the body; XCDR1 aligns 8-byte values to 8, XCDR2 to 4.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <type_traits>

namespace fivebar::dds::cdr {

/// How a body is encoded.
struct Layout {
  bool swapped = false;  ///< byte order differs from this host's
  bool xcdr2 = false;  ///< XCDR2: 8-byte values aligned to 4, sequences of structs after a DHEADER
  std::size_t max_alignment() const noexcept { return xcdr2 ? 4 : 8; }
};

template <class T>
T byteswap(T value) noexcept {
  static_assert(std::is_trivially_copyable_v<T> && (sizeof(T) == 4 || sizeof(T) == 8));
  if constexpr (sizeof(T) == 4) {
    return std::bit_cast<T>(__builtin_bswap32(std::bit_cast<std::uint32_t>(value)));
  } else {
    return std::bit_cast<T>(__builtin_bswap64(std::bit_cast<std::uint64_t>(value)));
  }
}

/// Writes a body into a buffer sized beforehand, or only counts its bytes (no buffer). Never
/// allocates.
class Writer {
 public:
  explicit Writer(std::byte* body = nullptr, Layout layout = {}) noexcept
      : body_(body), layout_(layout) {}

  /// Zero padding up to a multiple of alignment (capped at the layout's maximum).
  void align(std::size_t alignment) noexcept {
    const std::size_t a = alignment < layout_.max_alignment() ? alignment : layout_.max_alignment();
    const std::size_t padded = (size_ + a - 1) / a * a;
    if (body_ != nullptr) std::memset(body_ + size_, 0, padded - size_);
    size_ = padded;
  }
  template <class T>
  void put(T value) noexcept {
    align(sizeof(T));
    if (layout_.swapped) value = byteswap(value);
    put_bytes(&value, sizeof(T));
  }
  /// A string: its length with the NUL, its characters, the NUL.
  void put_string(std::string_view text) noexcept {
    put(static_cast<std::uint32_t>(text.size() + 1));
    put_bytes(text.data(), text.size());
    put_bytes("", 1);
  }
  void put_bytes(const void* data, std::size_t size) noexcept {
    if (body_ != nullptr && size > 0) std::memcpy(body_ + size_, data, size);
    size_ += size;
  }
  std::size_t size() const noexcept { return size_; }

 private:
  std::byte* body_;
  Layout layout_;
  std::size_t size_ = 0;
};

/// Reads a body; every get checks the bounds and returns false when the bytes run out or do not
/// hold what is asked, leaving the cursor where it was. Never allocates.
class Reader {
 public:
  Reader(const std::byte* body, std::size_t size, Layout layout) noexcept
      : body_(body), size_(size), layout_(layout) {}

  const Layout& layout() const noexcept { return layout_; }
  std::size_t remaining() const noexcept { return size_ - offset_; }

  bool align(std::size_t alignment) noexcept {
    const std::size_t a = alignment < layout_.max_alignment() ? alignment : layout_.max_alignment();
    const std::size_t padded = (offset_ + a - 1) / a * a;
    if (padded > size_) return false;
    offset_ = padded;
    return true;
  }
  template <class T>
  bool get(T& value) noexcept {
    const std::size_t start = offset_;
    if (!align(sizeof(T)) || remaining() < sizeof(T)) {
      offset_ = start;
      return false;
    }
    std::memcpy(&value, body_ + offset_, sizeof(T));
    if (layout_.swapped) value = byteswap(value);
    offset_ += sizeof(T);
    return true;
  }
  /// A string of at most N - 1 characters into a char[N] (zero-filled after it), as idlc lays out
  /// string<N-1>: its length must count the NUL that ends it.
  template <std::size_t N>
  bool get_string(char (&field)[N]) noexcept {
    const std::size_t start = offset_;
    std::uint32_t length = 0;
    if (!get(length) || length == 0 || length > N || remaining() < length ||
        body_[offset_ + length - 1] != std::byte{0}) {
      offset_ = start;
      return false;
    }
    std::memcpy(field, body_ + offset_, length);
    std::memset(field + length, 0, N - length);
    offset_ += length;
    return true;
  }
  /// The next size bytes, in place; nullptr when fewer remain.
  const std::byte* take(std::size_t size) noexcept {
    if (remaining() < size) return nullptr;
    const std::byte* data = body_ + offset_;
    offset_ += size;
    return data;
  }

 private:
  const std::byte* body_;
  std::size_t size_;
  Layout layout_;
  std::size_t offset_ = 0;
};

}  // namespace fivebar::dds::cdr
