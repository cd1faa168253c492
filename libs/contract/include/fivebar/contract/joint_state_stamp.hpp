#pragma once

// The key and sequence number of a serialized fivebar::JointState, read in place (the logger
// counts gaps per robot without decoding a sample).

#include <cstdint>
#include <string_view>

#include "fivebar/dds/serialized.hpp"

namespace fivebar::contract {

/// The first two fields of a JointState.
struct JointStateStamp {
  std::string_view robot_id;  ///< points into the bytes
  std::uint64_t sequence_number = 0;
};
/// Reads the first two fields of a serialized JointState without decoding the rest; false when
/// the bytes cannot be one. Never allocates.
inline bool peek_joint_state(dds::SerializedView bytes, JointStateStamp& stamp) noexcept {
  return dds::peek_string_and_number(bytes, stamp.robot_id, stamp.sequence_number);
}

}  // namespace fivebar::contract
