#include "fivebar/contract/catalog.hpp"

#include <algorithm>
#include <array>

#include "fivebar/contract/types.hpp"

namespace fivebar::contract {
namespace {

using dds::Profile;
using dds::TopicEntry;

template <dds::Message T>
constexpr TopicEntry entry(const char* name, Profile profile, bool command = false) {
  return {name, dds::TypeSupport<T>::descriptor->m_typename, dds::TypeSupport<T>::descriptor,
          profile, command};
}

const std::array kCatalog{
    entry<fivebar_PlanRequest>(fivebar_topic_names_PLAN_REQUEST, Profile::Command, true),
    entry<fivebar_PlanResponse>(fivebar_topic_names_PLAN_RESPONSE, Profile::Command),
    entry<fivebar_RobotDescription>(fivebar_topic_names_ROBOT_DESCRIPTION, Profile::Durable),
    entry<fivebar_ObstacleCommand>(fivebar_topic_names_OBSTACLE_COMMAND, Profile::Command, true),
    entry<fivebar_ObstacleReply>(fivebar_topic_names_OBSTACLE_REPLY, Profile::Command),
    entry<fivebar_ObstacleSet>(fivebar_topic_names_OBSTACLE_SET, Profile::Durable),
    entry<fivebar_JointSpaceMap>(fivebar_topic_names_JOINT_SPACE_MAP, Profile::Durable),
    entry<fivebar_ExecutionCommand>(fivebar_topic_names_EXECUTION_COMMAND, Profile::Command, true),
    entry<fivebar_ExecutionAck>(fivebar_topic_names_EXECUTION_ACK, Profile::Command),
    entry<fivebar_ExecutionStatus>(fivebar_topic_names_EXECUTION_STATUS, Profile::State),
    entry<fivebar_JointState>(fivebar_topic_names_JOINT_STATE, Profile::State),
    entry<fivebar_JointState>(fivebar_topic_names_JOINT_STATE_MONITOR, Profile::Telemetry),
    entry<fivebar_ServiceStatus>(fivebar_topic_names_SERVICE_STATUS, Profile::Durable),
    entry<fivebar_LoggerCommand>(fivebar_topic_names_LOGGER_COMMAND, Profile::Command, true),
    entry<fivebar_LoggerReply>(fivebar_topic_names_LOGGER_REPLY, Profile::Command),
    entry<fivebar_LoggerStatus>(fivebar_topic_names_LOGGER_STATUS, Profile::State),
};

}  // namespace

std::span<const dds::TopicEntry> topic_catalog() noexcept {
  return kCatalog;
}

const dds::TopicEntry* find_topic(std::string_view name) noexcept {
  const auto* found = std::find_if(kCatalog.begin(), kCatalog.end(),
                                   [&](const TopicEntry& e) { return e.name == name; });
  return found == kCatalog.end() ? nullptr : found;
}

}  // namespace fivebar::contract
