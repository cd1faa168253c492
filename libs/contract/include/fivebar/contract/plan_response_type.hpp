#pragma once

// fivebar::PlanResponse with the fast serdata (fivebar/dds/fast_serdata.hpp): its trajectory points
// are copied in one block where Cyclone's generic CDR writes, checks and reads them field by field,
// most of the CPU a plan reply cost on both ends (docs/performance.md, mesh). Every
// Topic<fivebar_PlanResponse> uses it (types.hpp).

#include <dds/dds.h>

struct ddsi_sertype;

namespace fivebar::contract {

/// A new, unregistered sertype (one reference, ddsi_sertype_unref frees it); null when out of
/// memory. For the tests and benchmarks of the serdata; topics are made with the function below.
ddsi_sertype* new_plan_response_sertype() noexcept;

/// Creates a topic of fivebar::PlanResponse with our sertype; a negative DDS_RETCODE on failure.
dds_entity_t create_plan_response_topic(dds_entity_t participant, const char* name) noexcept;

}  // namespace fivebar::contract
