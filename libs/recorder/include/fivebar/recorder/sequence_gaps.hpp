#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>

namespace fivebar::recorder {

/// Counts samples missing from numbered streams (JointState.sequence_number, one stream per
/// robot): a step from n to n + k + 1 means k lost; a repeat is ignored; a step back (the source
/// restarted) starts the stream afresh without counting.
class GapCounter {
 public:
  /// Samples missing just before this one in its stream (0 for the first of a stream). Allocates
  /// only for a stream it has not seen.
  std::uint64_t observe(std::string_view stream, std::uint64_t sequence_number);
  std::uint64_t lost() const noexcept { return lost_; }  ///< summed over every stream

 private:
  std::map<std::string, std::uint64_t, std::less<>> last_;
  std::uint64_t lost_ = 0;
};

}  // namespace fivebar::recorder
