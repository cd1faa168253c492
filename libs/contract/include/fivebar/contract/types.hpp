#pragma once

// TypeSupport of every type of the contract (idl/fivebar/*.idl) and its topic names.

#include "fivebar/contract/plan_response_type.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/environment.h"
#include "fivebar/execution.h"
#include "fivebar/plan.h"
#include "fivebar/status.h"
#include "fivebar/topics.h"

// A TypeSupport may also give `create_topic(participant, name)`, for a sertype of our own.
#define FIVEBAR_DDS_TYPE(T)                                                \
  template <>                                                              \
  struct fivebar::dds::TypeSupport<T> {                                    \
    static constexpr const dds_topic_descriptor_t* descriptor = &T##_desc; \
    static constexpr std::string_view name = #T;                           \
  }

FIVEBAR_DDS_TYPE(fivebar_PlanRequest);
template <>
struct fivebar::dds::TypeSupport<fivebar_PlanResponse> {
  static constexpr const dds_topic_descriptor_t* descriptor = &fivebar_PlanResponse_desc;
  static constexpr std::string_view name = "fivebar_PlanResponse";
  static dds_entity_t create_topic(dds_entity_t participant, const char* topic_name) noexcept {
    return contract::create_plan_response_topic(participant, topic_name);
  }
};
FIVEBAR_DDS_TYPE(fivebar_RobotDescription);
FIVEBAR_DDS_TYPE(fivebar_ObstacleCommand);
FIVEBAR_DDS_TYPE(fivebar_ObstacleReply);
FIVEBAR_DDS_TYPE(fivebar_ObstacleSet);
FIVEBAR_DDS_TYPE(fivebar_JointSpaceMap);
FIVEBAR_DDS_TYPE(fivebar_ExecutionCommand);
FIVEBAR_DDS_TYPE(fivebar_ExecutionAck);
FIVEBAR_DDS_TYPE(fivebar_ExecutionStatus);
FIVEBAR_DDS_TYPE(fivebar_JointState);
FIVEBAR_DDS_TYPE(fivebar_ServiceStatus);
FIVEBAR_DDS_TYPE(fivebar_LoggerCommand);
FIVEBAR_DDS_TYPE(fivebar_LoggerReply);
FIVEBAR_DDS_TYPE(fivebar_LoggerStatus);
