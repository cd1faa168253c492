#include "fivebar/dds/request_writers.hpp"

#include <algorithm>

#include "fivebar/dds/error.hpp"

namespace fivebar::dds {

RequestWriters::RequestWriters(const Participant& participant, const TopicEntry& topic,
                               std::size_t capacity)
    : topic_(participant, topic),
      reader_(participant, topic_, reader_qos(topic.profile)),
      recent_(capacity) {
  if (capacity == 0) throw UsageError("RequestWriters: capacity must be at least 1");
  dds_listener_t* listener = dds_create_listener(this);
  dds_lset_liveliness_changed(listener, &RequestWriters::on_liveliness_changed);
  set_listener(reader_.handle(), listener, this,
               "listen to the liveliness of the writers of '" + topic_.name() + "'");
}

RequestWriters::~RequestWriters() {
  clear_listener(reader_.handle(), this);
}

void RequestWriters::on_liveliness_changed(dds_entity_t, dds_liveliness_changed_status_t status,
                                           void* self) noexcept {
  const CycloneCall call(self);
  // One call per change of one writer (last_publication_handle): it became alive when the
  // alive count grew, else it left or its lease ended.
  auto& writers = *static_cast<RequestWriters*>(self);
  std::scoped_lock lock(writers.mutex_);
  try {
    writers.alive_[status.last_publication_handle] = status.alive_count_change > 0;
    if (writers.alive_.size() > kMaxWriters) {
      std::erase_if(writers.alive_, [](const auto& writer) { return !writer.second; });
    }
  } catch (...) {  // out of memory: this writer stays unknown; nothing may throw into Cyclone
  }
}

void RequestWriters::note(SerializedView bytes, const dds_sample_info_t& info) {
  RequestKey key;
  if (!peek_request_key(bytes, key)) return;
  Written& slot = recent_[next_];
  slot.client_id.assign(key.client_id);
  slot.id = key.id;
  slot.writer = info.publication_handle;
  next_ = (next_ + 1) % recent_.size();
}

void RequestWriters::take() {
  auto keep = [this](SerializedView bytes, const dds_sample_info_t& info) { note(bytes, info); };
  while (reader_.take(keep).count > 0) {
  }
}

dds_instance_handle_t RequestWriters::writer_of(std::string_view client_id,
                                                std::uint64_t id) const {
  const auto written = std::find_if(recent_.begin(), recent_.end(), [&](const Written& w) {
    return w.writer != 0 && w.id == id && w.client_id == client_id;
  });
  return written == recent_.end() ? 0 : written->writer;
}

WriterLiveliness RequestWriters::liveliness(std::string_view client_id, std::uint64_t id) const {
  return liveliness(writer_of(client_id, id));
}

WriterLiveliness RequestWriters::liveliness(dds_instance_handle_t writer) const {
  if (writer == 0) return WriterLiveliness::Unknown;
  std::scoped_lock lock(mutex_);
  const auto seen = alive_.find(writer);
  if (seen == alive_.end()) return WriterLiveliness::Unknown;
  return seen->second ? WriterLiveliness::Alive : WriterLiveliness::Lost;
}

}  // namespace fivebar::dds
