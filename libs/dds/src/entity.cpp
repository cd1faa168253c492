#include "fivebar/dds/entity.hpp"

#include <utility>

#include "fivebar/dds/domain.hpp"
#include "fivebar/dds/error.hpp"

namespace fivebar::dds {

Entity::Entity(dds_entity_t result, const std::string& what) : handle_(check(result, what)) {}
Entity::Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = std::exchange(other.handle_, 0);
  }
  return *this;
}
Entity::~Entity() {
  reset();
}

void Entity::reset() noexcept {
  if (handle_ > 0) static_cast<void>(dds_delete(handle_));
  handle_ = 0;
}

std::size_t Entity::child_count() const {
  return static_cast<std::size_t>(check(dds_get_children(handle_, nullptr, 0), "count children"));
}

Participant::Participant(dds_domainid_t domain_id, const Qos* qos)
    : Entity(dds_create_participant(domain_id, qos != nullptr ? qos->get() : nullptr, nullptr),
             "create participant in domain " + std::to_string(domain_id)) {
  // Writers queue what they write until flushed: every Writer call flushes unless told to go with
  // the next (Send), so nothing waits in a queue. Cyclone's switch is per process: it reaches the
  // domains and writers that exist and the writers created in those domains later.
  dds_write_set_batch(true);
}

Participant::Participant(const DomainConfig& config)
    : Participant((config.validate(), config.domain_id)) {}

dds_domainid_t Participant::domain_id() const {
  dds_domainid_t id = 0;
  check(dds_get_domainid(handle(), &id), "get domain id");
  return id;
}

namespace {
std::string partition_list(const std::vector<std::string>& partitions) {
  std::string text;
  for (const auto& name : partitions) text += (text.empty() ? "" : ",") + name;
  return text.empty() ? "default partition" : "partitions " + text;
}
}  // namespace

Publisher::Publisher(const Participant& participant, const std::vector<std::string>& partitions)
    : Entity(
          dds_create_publisher(participant.handle(), Qos().partitions(partitions).get(), nullptr),
          "create publisher in " + partition_list(partitions)) {}

Subscriber::Subscriber(const Participant& participant, const std::vector<std::string>& partitions)
    : Entity(
          dds_create_subscriber(participant.handle(), Qos().partitions(partitions).get(), nullptr),
          "create subscriber in " + partition_list(partitions)) {}

GuardCondition::GuardCondition(const Participant& participant)
    : Entity(dds_create_guardcondition(participant.handle()), "create guard condition") {}
void GuardCondition::trigger() noexcept {
  static_cast<void>(dds_set_guardcondition(handle(), true));
}
bool GuardCondition::take() noexcept {
  bool triggered = false;
  return dds_take_guardcondition(handle(), &triggered) == DDS_RETCODE_OK && triggered;
}

ReadCondition::ReadCondition(dds_entity_t reader, uint32_t mask)
    : Entity(dds_create_readcondition(reader, mask), "create read condition") {}

WaitSet::WaitSet(const Participant& participant)
    : Entity(dds_create_waitset(participant.handle()), "create waitset") {}
WaitSet::WaitSet(dds_entity_t entity)
    : Entity(dds_create_waitset(dds_get_participant(entity)), "create waitset") {}
void WaitSet::attach(const Entity& condition, dds_attach_t argument) {
  check(dds_waitset_attach(handle(), condition.handle(), argument), "attach to waitset");
}
void WaitSet::detach(const Entity& condition) {
  check(dds_waitset_detach(handle(), condition.handle()), "detach from waitset");
}
dds_return_t WaitSet::wait(std::span<dds_attach_t> triggered, dds_duration_t timeout) noexcept {
  return dds_waitset_wait(handle(), triggered.data(), triggered.size(), timeout);
}

void set_data_listener(dds_entity_t reader, void (*callback)(dds_entity_t, void*), void* argument,
                       const std::string& what) {
  dds_listener_t* listener = dds_create_listener(argument);
  dds_lset_data_available(listener, callback);
  set_listener(reader, listener, argument, what);
}

void set_listener(dds_entity_t entity, dds_listener_t* listener, const void* argument,
                  const std::string& what) {
  handed_to_cyclone(argument);
  const dds_return_t code = dds_set_listener(entity, listener);  // copies the listener
  dds_delete_listener(listener);
  check(code, what);
}

void clear_listener(dds_entity_t entity, const void* argument) noexcept {
  static_cast<void>(dds_set_listener(entity, nullptr));
  taken_from_cyclone(argument);
}

}  // namespace fivebar::dds
