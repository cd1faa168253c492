#pragma once

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "fivebar/dds/error.hpp"

namespace fivebar::dds {

/// A generated C type with its topic descriptor; specialised for every contract type in types.hpp.
template <class T>
struct TypeSupport;

/// A type with a TypeSupport: usable with Topic, Writer, Reader, Sample.
template <class T>
concept Message = std::is_trivially_copyable_v<T> && requires {
  { TypeSupport<T>::descriptor } -> std::convertible_to<const dds_topic_descriptor_t*>;
};

/// Bounded string `string<N-1>` (idlc makes it char[N]): copies value when it fits and has no NUL;
/// otherwise returns false and leaves field as it was. Never allocates.
template <std::size_t N>
[[nodiscard]] bool set_string(char (&field)[N], std::string_view value) noexcept {
  if (value.size() >= N || value.find('\0') != std::string_view::npos) return false;
  if (!value.empty()) std::memcpy(field, value.data(), value.size());  // an empty view may be null
  field[value.size()] = '\0';
  return true;
}

/// As set_string, but throws UsageError naming the field and the bound (setup paths, validation).
template <std::size_t N>
void assign_string(char (&field)[N], std::string_view value, std::string_view field_name) {
  if (!set_string(field, value)) {
    throw UsageError(std::string(field_name) + ": " + std::to_string(value.size()) +
                     " characters do not fit its bound of " + std::to_string(N - 1) +
                     (value.find('\0') != std::string_view::npos ? " or contain a NUL" : ""));
  }
}

/// The text of a bounded string field, up to its first NUL.
template <std::size_t N>
std::string_view view(const char (&field)[N]) noexcept {
  return {field, strnlen(field, N)};
}

/// A generated dds_sequence_* type.
template <class S>
concept Sequence = requires(S s) {
  s._maximum;
  s._length;
  s._buffer;
  s._release;
};

/// Elements of a sequence.
template <Sequence S>
auto elements(S& sequence) noexcept {
  return std::span(sequence._buffer, sequence._length);
}

/// Sets the length of a sequence, growing its buffer (dds_realloc, so dds_sample_free frees it)
/// only when needed; new elements are zeroed. Throws OutOfResourcesError when memory runs out.
template <Sequence S>
void resize(S& sequence, std::uint32_t length) {
  using Element = std::remove_pointer_t<decltype(sequence._buffer)>;
  if (length > sequence._maximum) {
    if (sequence._buffer != nullptr && !sequence._release) {
      throw UsageError("cannot grow a sequence that does not own its buffer");
    }
    auto* grown = static_cast<Element*>(dds_realloc(sequence._buffer, sizeof(Element) * length));
    if (grown == nullptr) throw_error(DDS_RETCODE_OUT_OF_RESOURCES, "grow sequence");
    std::memset(static_cast<void*>(grown + sequence._maximum), 0,
                sizeof(Element) * (length - sequence._maximum));
    sequence._buffer = grown;
    sequence._maximum = length;
    sequence._release = true;
  }
  sequence._length = length;
}

/// Owner of one generated sample: zeroed on creation, its sequences and strings freed with
/// dds_sample_free on destruction. Move-only; moving swaps the (shallow) C structs.
template <Message T>
class Sample {
 public:
  Sample() noexcept { std::memset(static_cast<void*>(&value_), 0, sizeof(T)); }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  Sample(Sample&& other) noexcept : Sample() { swap(other.value_); }
  Sample& operator=(Sample&& other) noexcept {
    swap(other.value_);
    return *this;
  }
  ~Sample() { dds_sample_free(&value_, TypeSupport<T>::descriptor, DDS_FREE_CONTENTS); }

  T& operator*() noexcept { return value_; }
  const T& operator*() const noexcept { return value_; }
  T* operator->() noexcept { return &value_; }
  const T* operator->() const noexcept { return &value_; }
  T* get() noexcept { return &value_; }
  const T* get() const noexcept { return &value_; }

  /// Exchanges contents with a raw sample (e.g. one in a SampleBuffer); ownership follows the data.
  void swap(T& other) noexcept { std::swap(value_, other); }
  /// Frees the contents and zeroes the sample.
  void clear() noexcept {
    dds_sample_free(&value_, TypeSupport<T>::descriptor, DDS_FREE_CONTENTS);
    std::memset(static_cast<void*>(&value_), 0, sizeof(T));
  }

 private:
  T value_;
};

}  // namespace fivebar::dds
