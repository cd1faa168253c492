#include "fivebar/recorder/sequence_gaps.hpp"

namespace fivebar::recorder {

std::uint64_t GapCounter::observe(std::string_view stream, std::uint64_t sequence_number) {
  const auto it = last_.find(stream);
  if (it == last_.end()) {
    last_.emplace(std::string(stream), sequence_number);
    return 0;
  }
  const std::uint64_t last = it->second;
  if (sequence_number == last) return 0;
  it->second = sequence_number;
  if (sequence_number < last) return 0;
  const std::uint64_t missing = sequence_number - last - 1;
  lost_ += missing;
  return missing;
}

}  // namespace fivebar::recorder
