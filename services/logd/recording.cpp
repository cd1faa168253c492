#include "logd/recording.hpp"

#include <array>

#include "fivebar/contract/joint_state_stamp.hpp"
#include "fivebar/dds/matching.hpp"
#include "fivebar/foxglove/idl_schemas.hpp"
#include "fivebar/topics.h"

namespace fivebar::logd {
namespace {

/// "fivebar-20240131-154502.123": the run's start in UTC, to the millisecond.
std::string automatic_base_name(std::int64_t now_ns) {
  return "fivebar-" + recorder::utc_text(now_ns, "%Y%m%d-%H%M%S");
}

/// Keep every sample: the profile's reliability and durability, but the whole history.
dds::Qos recording_qos(dds::Profile profile) {
  dds::Qos qos = dds::reader_qos(profile);
  qos.keep_all();
  return qos;
}

/// The recording participant's lease: how long a vendor that misses its end (Fast DDS 2.9) still
/// counts its readers (recording.hpp).
const dds::Qos* recording_participant_qos() {
  static const dds::Qos qos = dds::Qos().liveliness_automatic(dds::kLivelinessLease);
  return &qos;
}

/// The format a file of that extension is in; `otherwise` for another extension.
recorder::LogFormat format_of(const std::string& extension, recorder::LogFormat otherwise) {
  for (auto format : {recorder::LogFormat::Mcap, recorder::LogFormat::Sqlite}) {
    if (extension == recorder::file_extension(format)) return format;
  }
  return otherwise;
}

std::string join(const std::set<std::string>& lines) {
  std::string text;
  for (const auto& line : lines) text += (text.empty() ? "" : "\n") + line;
  return text;
}

}  // namespace

Recording::Recording(const dds::Participant& participant, RecordingOptions options,
                     std::shared_ptr<spdlog::logger> logger)
    : options_(std::move(options)),
      logger_(std::move(logger)),
      participant_(participant.domain_id(), recording_participant_qos()),
      service_topic_(participant_, fivebar_topic_names_SERVICE_STATUS),
      services_(participant_, service_topic_, dds::reader_qos(dds::Profile::Durable).keep_last(4)),
      robot_topic_(participant_, fivebar_topic_names_ROBOT_DESCRIPTION),
      robot_descriptions_(participant_, robot_topic_, dds::reader_qos(dds::Profile::Durable)),
      wake_(participant_),
      waitset_(participant_) {
  run_start_ns_ = recorder::wall_clock_ns();
  run_id_ = automatic_base_name(run_start_ns_);
  extension_ = recorder::file_extension(options_.format);
  // Two runs started within the same millisecond (a restart loop) still get distinct names.
  for (int n = 2; std::filesystem::exists(options_.directory / (run_id_ + "_0" + extension_));
       ++n) {
    run_id_ = automatic_base_name(run_start_ns_) + "-" + std::to_string(n);
  }
  base_name_ = run_id_;
  std::int64_t id = 0;
  for (const dds::TopicEntry* entry : options_.topics) {
    dds::UntypedTopic topic(participant_, *entry);
    dds::SerializedReader reader(participant_, topic, recording_qos(entry->profile));
    streams_.push_back(std::make_unique<Stream>(entry, ++id, std::move(topic), std::move(reader)));
  }
  writer_ = open_file(options_.first_file);
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    waitset_.attach(streams_[i]->reader.data_condition(), static_cast<dds_attach_t>(i));
  }
  waitset_.attach(wake_, static_cast<dds_attach_t>(streams_.size()));
  next_commit_ = Clock::now() + options_.batch;
  receiver_ = std::thread([this] { receive(); });
}

Recording::~Recording() {
  try {
    finish();
  } catch (const std::exception& error) {
    logger_->error("closing {}: {}", writer_ ? writer_->path().string() : std::string("the log"),
                   error.what());
  }
}

void Recording::receive() {
  std::array<dds_attach_t, 64> triggered{};
  while (!stop_.load()) {
    static_cast<void>(waitset_.wait(triggered, DDS_MSECS(200)));
    for (auto& stream : streams_) drain(*stream);
  }
}

void Recording::drain(Stream& stream) {
  auto keep = [&](dds::SerializedView bytes, const dds_sample_info_t&) {
    if (stream.sequenced) {
      contract::JointStateStamp stamp;
      if (contract::peek_joint_state(bytes, stamp)) {
        stream.gap_lost += stream.gaps.observe(stamp.robot_id, stamp.sequence_number);
        if (!robots_.contains(stamp.robot_id)) robots_.emplace(stamp.robot_id);
      }
    }
    pending_.add(stream.id, recorder::wall_clock_ns(), bytes);
  };
  std::scoped_lock lock(mutex_);
  while (stream.reader.take(keep).count == dds::SerializedReader::kBatch) {
  }
}

void Recording::service(Clock::time_point now) {
  if (finished_ || write_failed_ || now < next_commit_) return;
  commit(Commit::WhenChanged);
  next_commit_ = now + options_.batch;
  const bool too_big = options_.split_size > 0 && file_bytes_ >= options_.split_size;
  const bool too_long =
      options_.split_duration.count() > 0 && now - file_opened_ >= options_.split_duration;
  if (too_big || too_long) split();
}

void Recording::split(const std::string& file_name) {
  if (finished_) return;
  commit(Commit::Always);
  // The new file first: when it cannot be made, recording goes on in the current one.
  auto next = open_file(file_name);
  writer_->close();
  writer_ = std::move(next);
  committed_metadata_.clear();
}

void Recording::finish() {
  if (finished_) return;
  finished_ = true;
  stop_ = true;
  wake_.trigger();
  if (receiver_.joinable()) receiver_.join();
  if (!write_failed_) {
    for (auto& stream : streams_) drain(*stream);
    commit(Commit::Always);
  }
  writer_->close();
  logger_->info("closed {}: {} samples in {} files, {} lost", writer_->path().string(), samples_,
                files_, total_lost());
}

void Recording::commit(Commit when) {
  {
    std::scoped_lock lock(mutex_);
    pending_.swap(committing_);
  }
  collect_metadata();
  bool qos_changed = false;
  std::vector<std::uint64_t> rows(streams_.size() + 1, 0);  // per topic id
  for (const auto& row : committing_.rows()) ++rows[static_cast<std::size_t>(row.topic_id)];
  for (auto& stream : streams_) {
    stream->dds_lost = stream->reader.losses().total();
    // The QoS every writer seen during this file offered, once discovery has shown them.
    const dds::MatchCounts matches = stream->reader.match_counts();
    if (matches != stream->matches_seen) {
      stream->matches_seen = matches;
      const std::size_t known = stream->offered_qos.size();
      for (auto& qos : dds::matched_writer_qos(stream->reader.handle()))
        stream->offered_qos.insert(std::move(qos));
      if (stream->offered_qos.size() != known) {
        writer_->set_offered_qos(stream->id, join(stream->offered_qos));
        qos_changed = true;
      }
    }
  }
  recorder::Metadata metadata = file_metadata();
  // An idle logger would otherwise rewrite the same pages every window (disk wear, WAL growth).
  if (when == Commit::WhenChanged && committing_.empty() && !qos_changed &&
      metadata == committed_metadata_) {
    return;
  }
  try {
    writer_->commit(committing_, metadata);
  } catch (...) {
    write_failed_ = true;  // a later batch written after this lost one would leave a hole
    committing_.clear();
    throw;
  }
  committed_metadata_ = std::move(metadata);
  for (auto& stream : streams_) stream->committed += rows[static_cast<std::size_t>(stream->id)];
  samples_ += committing_.size();
  committing_.clear();
  file_bytes_ = writer_->size_bytes();
}

void Recording::collect_metadata() {
  auto& statuses = service_buffer_;
  while (services_.take(statuses).count > 0) {
    for (std::size_t i = 0; i < statuses.size(); ++i) {
      if (!statuses.valid(i)) continue;
      const auto& status = statuses[i];
      services_seen_[std::string(dds::view(status.service_name)) + "/" +
                     std::string(dds::view(status.instance_id))] =
          std::string(dds::view(status.version)) + " " + std::string(dds::view(status.git_commit));
      std::scoped_lock lock(mutex_);
      if (status.robot_id[0] != '\0') robots_.emplace(dds::view(status.robot_id));
    }
  }
  auto& descriptions = robot_buffer_;
  while (robot_descriptions_.take(descriptions).count > 0) {
    for (std::size_t i = 0; i < descriptions.size(); ++i) {
      std::scoped_lock lock(mutex_);
      if (descriptions.valid(i)) robots_.emplace(dds::view(descriptions[i].robot_id));
    }
  }
}

recorder::Metadata Recording::file_metadata() {
  recorder::Metadata metadata;
  std::uint64_t lost = 0;
  {
    std::scoped_lock lock(mutex_);
    std::string robots;
    for (const auto& robot : robots_) robots += (robots.empty() ? "" : ",") + robot;
    metadata[std::string(recorder::keys::kRobots)] = robots;
    for (const auto& stream : streams_) {
      const std::uint64_t in_file = stream->lost() - stream->lost_at_file_start;
      lost += in_file;
      metadata[std::string(recorder::keys::kLostPrefix) + std::string(stream->entry->name)] =
          std::to_string(in_file);
    }
  }
  metadata[std::string(recorder::keys::kLostSamples)] = std::to_string(lost);
  for (const auto& [service, version] : services_seen_) {
    metadata[std::string(recorder::keys::kServicePrefix) + service] = version;
  }
  return metadata;
}

std::uint64_t Recording::total_lost() const {
  std::scoped_lock lock(mutex_);
  std::uint64_t lost = 0;
  for (const auto& stream : streams_) lost += stream->lost();
  return lost;
}

std::unique_ptr<recorder::LogWriter> Recording::open_file(const std::string& file_name) {
  recorder::Metadata metadata = options_.metadata;
  metadata[std::string(recorder::keys::kFileIndex)] = std::to_string(files_);
  metadata[std::string(recorder::keys::kRunId)] = run_id_;
  // A chosen name; the automatic names of later splits follow it.
  const std::filesystem::path chosen(file_name);
  const std::string base = file_name.empty() ? base_name_ : chosen.stem().string();
  const std::string extension = file_name.empty() ? extension_ : chosen.extension().string();
  const std::filesystem::path path =
      options_.directory /
      (file_name.empty() ? base + "_" + std::to_string(files_) + extension : file_name);
  auto writer =
      std::make_unique<recorder::LogWriter>(path, metadata, format_of(extension, options_.format));
  base_name_ = base;
  extension_ = extension;
  for (const auto& stream : streams_) {
    const auto current = dds::matched_writer_qos(stream->reader.handle());
    stream->offered_qos = {current.begin(), current.end()};
    const std::string type(stream->entry->type_name);
    writer->add_topic(stream->id,
                      {std::string(stream->entry->name), type, "cdr", join(stream->offered_qos),
                       std::string(foxglove::idl_schema(type))});
  }
  {
    std::scoped_lock lock(mutex_);
    for (auto& stream : streams_) stream->lost_at_file_start = stream->lost();
  }
  ++files_;
  file_opened_ = Clock::now();
  file_bytes_ = writer->size_bytes();
  logger_->info("recording to {}", writer->path().string());
  return writer;
}

RecordingStats Recording::stats() const {
  RecordingStats stats{writer_ ? writer_->path() : std::filesystem::path(),
                       files_,
                       samples_,
                       total_lost(),
                       file_bytes_,
                       static_cast<double>(run_start_ns_) * 1e-9,
                       std::chrono::duration<double>(Clock::now() - file_opened_).count(),
                       {}};
  std::scoped_lock lock(mutex_);
  for (const auto& stream : streams_)
    stats.topics.push_back({std::string(stream->entry->name), stream->committed, stream->lost()});
  return stats;
}

}  // namespace fivebar::logd
