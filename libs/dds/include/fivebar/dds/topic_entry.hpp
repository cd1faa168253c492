#pragma once

// A topic described by name, type, QoS profile and role, for code that handles topics by name
// (logger, replay, request writers); a contract lists its topics so (fivebar/contract/catalog.hpp).

#include <dds/dds.h>

#include <string_view>

#include "fivebar/dds/qos.hpp"

namespace fivebar::dds {

/// One topic handled by name.
struct TopicEntry {
  std::string_view name;                     ///< e.g. fivebar/joint_state
  std::string_view type_name;                ///< as on the wire, e.g. fivebar::JointState
  const dds_topic_descriptor_t* descriptor;  ///< idlc's descriptor of the type
  Profile profile;                           ///< QoS profile its writers use
  bool command;  ///< a request or command that makes a service act (never replayed)
};

}  // namespace fivebar::dds
