#pragma once

// The topics of the contract (idl/fivebar/topics.idl, idl/README.md): name, type, QoS profile and
// whether the topic commands something, for code that handles topics by name (logger, replay).

#include <dds/dds.h>

#include <span>
#include <string_view>

#include "fivebar/dds/qos.hpp"

namespace fivebar::dds {

/// One topic of the contract.
struct TopicEntry {
  std::string_view name;                     ///< e.g. fivebar/joint_state
  std::string_view type_name;                ///< as on the wire, e.g. fivebar::JointState
  const dds_topic_descriptor_t* descriptor;  ///< idlc's descriptor of the type
  Profile profile;                           ///< QoS profile its writers use
  bool command;  ///< a request or command that makes a service act (never replayed)
};

/// Every topic of the contract, in the order of topics.idl.
std::span<const TopicEntry> topic_catalog() noexcept;
/// The entry of a topic name, nullptr when the contract has no such topic.
const TopicEntry* find_topic(std::string_view name) noexcept;

}  // namespace fivebar::dds
