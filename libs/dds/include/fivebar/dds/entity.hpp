#pragma once

#include <dds/dds.h>

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "fivebar/dds/qos.hpp"
#include "fivebar/dds/thread_sanitizer.hpp"

namespace fivebar::dds {

struct DomainConfig;

/// Move-only owner of one dds_entity_t; dds_delete in a destructor that never throws.
/// Declare children after their parent so that they go first.
class Entity {
 public:
  Entity() noexcept = default;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept;
  Entity& operator=(Entity&& other) noexcept;
  ~Entity();

  dds_entity_t handle() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }
  /// Deletes the entity (and its children) now.
  void reset() noexcept;
  /// Number of entities created under this one (a leak check).
  std::size_t child_count() const;

 protected:
  /// Adopts the result of a dds_create_* call; throws the typed Error with `what` when it failed.
  Entity(dds_entity_t result, const std::string& what);

 private:
  dds_entity_t handle_ = 0;
};

/// A domain participant.
class Participant : public Entity {
 public:
  explicit Participant(dds_domainid_t domain_id, const Qos* qos = nullptr);
  explicit Participant(const DomainConfig& config);
  dds_domainid_t domain_id() const;
};

/// A publisher in some partitions (empty: the default partition).
class Publisher : public Entity {
 public:
  explicit Publisher(const Participant& participant,
                     const std::vector<std::string>& partitions = {});
};

/// A subscriber in some partitions (empty: the default partition).
class Subscriber : public Entity {
 public:
  explicit Subscriber(const Participant& participant,
                      const std::vector<std::string>& partitions = {});
};

/// A guard condition, triggered by hand (e.g. to wake a waitset on shutdown).
class GuardCondition : public Entity {
 public:
  explicit GuardCondition(const Participant& participant);
  void trigger() noexcept;
  /// True when it was triggered; clears it.
  bool take() noexcept;
};

/// A read condition on a reader: triggers while the reader holds samples matching mask.
class ReadCondition : public Entity {
 public:
  ReadCondition(dds_entity_t reader, uint32_t mask = DDS_ANY_STATE);
};

/// A waitset: attach conditions with an argument, wait for some to trigger.
class WaitSet : public Entity {
 public:
  explicit WaitSet(const Participant& participant);
  /// A waitset in the participant that owns entity.
  explicit WaitSet(dds_entity_t entity);
  void attach(const Entity& condition, dds_attach_t argument);
  void detach(const Entity& condition);
  /// Number of triggered conditions written into triggered (0 on timeout), or a negative rc.
  [[nodiscard]] dds_return_t wait(std::span<dds_attach_t> triggered,
                                  dds_duration_t timeout) noexcept;
};

/// Calls callback(reader, argument) on the thread that delivers data to reader (Cyclone's receive
/// thread for remote writers, the writer's thread for local ones), never two calls at once;
/// replaces the reader's listener. Throws the typed Error with `what`.
void set_data_listener(dds_entity_t reader, void (*callback)(dds_entity_t, void*), void* argument,
                       const std::string& what);
/// Replaces the entity's listener by `listener` (built with dds_create_listener(argument) and
/// dds_lset_*), which it deletes. Throws the typed Error with `what`. Each callback begins with a
/// CycloneCall on its argument (thread_sanitizer.hpp).
void set_listener(dds_entity_t entity, dds_listener_t* listener, const void* argument,
                  const std::string& what);
/// Removes the entity's listener set with `argument`; returns once a call in progress has ended
/// (never call it from the callback).
void clear_listener(dds_entity_t entity, const void* argument) noexcept;

}  // namespace fivebar::dds
