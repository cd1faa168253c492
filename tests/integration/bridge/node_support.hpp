#pragma once

// What the tests that check our output with node scripts share: node, the scripts' directory (a
// copy of tests/bridge beside its npm packages), and the joint states DDS delivers to the test.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/execution.h"
#include "fivebar/topics.h"

namespace fivebar::test {

inline const std::string kNode = FIVEBAR_NODE;
/// A copy of tests/bridge/check_bridge.mjs beside its npm packages (ESM imports ignore NODE_PATH).
inline const std::string kJsDir = FIVEBAR_BRIDGE_JS_DIR;

inline void skip_without_node() {
  if (kNode.empty() || !std::filesystem::exists(kNode)) GTEST_SKIP() << "node not found: skipped";
  if (!std::filesystem::exists(kJsDir + "/node_modules/@foxglove/ws-protocol")) {
    GTEST_SKIP() << "npm packages of tests/bridge not installed in " << kJsDir << ": skipped";
  }
}

/// A joint state and its DDS source timestamp [ns].
struct Stamped {
  fivebar_JointState state{};
  dds_time_t source_timestamp = 0;
};

/// The joint states of fivebar/joint_state, kept by sequence number, for a while.
inline std::map<std::uint64_t, Stamped> joint_states_for(const dds::Participant& participant,
                                                         double seconds) {
  dds::Topic<fivebar_JointState> topic(participant, fivebar_topic_names_JOINT_STATE);
  dds::Reader<fivebar_JointState> reader(participant, topic,
                                         dds::reader_qos(dds::Profile::State).keep_last(4096));
  dds::SampleBuffer<fivebar_JointState> buffer(256);
  std::map<std::uint64_t, Stamped> samples;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (!reader.wait_for_data(DDS_MSECS(20))) continue;
    while (reader.take(buffer).count > 0) {
      for (std::size_t i = 0; i < buffer.size(); ++i) {
        if (buffer.valid(i)) {
          samples[buffer[i].sequence_number] = {buffer[i], buffer.info(i).source_timestamp};
        }
      }
    }
  }
  return samples;
}

/// The robot's last joint state on DDS (fivebar/joint_state, read for 0.5 s).
inline fivebar_JointState last_joint_state(const dds::Participant& participant) {
  const auto samples = joint_states_for(participant, 0.5);
  EXPECT_FALSE(samples.empty());
  return samples.empty() ? fivebar_JointState{} : samples.rbegin()->second.state;
}

}  // namespace fivebar::test
