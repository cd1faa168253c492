#pragma once

// The topics of the contract (idl/fivebar/topics.idl, idl/README.md): name, type, QoS profile and
// whether the topic commands something, for code that handles topics by name (logger, replay).

#include <span>
#include <string_view>

#include "fivebar/dds/topic_entry.hpp"

namespace fivebar::contract {

/// Every topic of the contract, in the order of topics.idl.
std::span<const dds::TopicEntry> topic_catalog() noexcept;
/// The entry of a topic name, nullptr when the contract has no such topic.
const dds::TopicEntry* find_topic(std::string_view name) noexcept;

}  // namespace fivebar::contract
