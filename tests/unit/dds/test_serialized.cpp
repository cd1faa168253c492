// Serialized samples: what the logger stores and replay sends. Domain 210 (loopback).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <set>
#include <string>
#include <thread>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/contract/joint_state_stamp.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/matching.hpp"
#include "fivebar/dds/serialized.hpp"

namespace fivebar::dds {
namespace {

[[maybe_unused]] const bool kLoopback = [] {
  return setenv("CYCLONEDDS_URI", "file://" FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml",
                1) == 0;
}();
constexpr dds_domainid_t kDomain = 210;
constexpr dds_duration_t kWait = DDS_SECS(5);

Sample<fivebar_JointState> joint_state(std::string_view robot, std::uint64_t sequence) {
  Sample<fivebar_JointState> state;
  assign_string(state->robot_id, robot, "robot_id");
  state->sequence_number = sequence;
  state->stamp = 12.5;
  state->position[0] = 1.25;
  state->position[1] = -7.5;
  state->effort[1] = 3.0;
  state->state = fivebar_STATE_HOLDING;
  state->working_mode = fivebar_WM_PLUS_MINUS;
  return state;
}

Sample<fivebar_LoggerStatus> logger_status() {
  Sample<fivebar_LoggerStatus> status;
  assign_string(status->logger_id, "host-42", "logger_id");
  assign_string(status->file_name, "/var/log/run_0.db3", "file_name");
  status->state = fivebar_LOGGER_RECORDING;
  status->samples = 123456789;
  resize(status->topics, 3);
  for (std::uint32_t i = 0; i < 3; ++i) {
    assign_string(status->topics._buffer[i].topic_name, "fivebar/topic_" + std::to_string(i),
                  "topic_name");
    status->topics._buffer[i].lost = i * 10;
  }
  return status;
}

void expect_same(const fivebar_LoggerStatus& a, const fivebar_LoggerStatus& b) {
  EXPECT_EQ(view(a.logger_id), view(b.logger_id));
  EXPECT_EQ(view(a.file_name), view(b.file_name));
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.samples, b.samples);
  ASSERT_EQ(a.topics._length, b.topics._length);
  for (std::uint32_t i = 0; i < a.topics._length; ++i) {
    EXPECT_EQ(view(a.topics._buffer[i].topic_name), view(b.topics._buffer[i].topic_name));
    EXPECT_EQ(a.topics._buffer[i].lost, b.topics._buffer[i].lost);
  }
}

TEST(Serialized, RoundTripsBothCdrVersions) {
  for (const Encoding encoding : {Encoding::Xcdr1, Encoding::Xcdr2}) {
    const auto sent = logger_status();
    const auto bytes = serialize(*sent, encoding);
    Sample<fivebar_LoggerStatus> back;
    ASSERT_TRUE(deserialize(bytes, back));
    expect_same(*sent, *back);
    // Decoding into a sample that already holds data replaces it.
    ASSERT_TRUE(deserialize(serialize(*logger_status(), encoding), back));
    expect_same(*sent, *back);
  }
}

TEST(Serialized, DeserializeRejectsWhatIsNotCdrOfTheType) {
  const auto good = serialize(*logger_status());
  Sample<fivebar_LoggerStatus> sample;
  assign_string(sample->logger_id, "untouched", "logger_id");
  std::vector<std::vector<std::byte>> bad;
  bad.emplace_back();                                              // empty
  bad.emplace_back(good.begin(), good.begin() + 3);                // shorter than the header
  bad.emplace_back(good.begin(), good.begin() + good.size() / 2);  // cut short
  auto wrong_header = good;
  wrong_header[1] = std::byte{0x03};  // PL_CDR: not a final type's encoding
  bad.push_back(wrong_header);
  auto long_string = good;
  long_string[4] = std::byte{0xff};  // logger_id longer than its bound
  bad.push_back(long_string);
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_FALSE(deserialize(bad[i], sample)) << "case " << i;
    EXPECT_EQ(view(sample->logger_id), "untouched") << "case " << i;
  }
}

TEST(Serialized, PeekReadsKeyAndSequenceAtEveryAlignment) {
  for (const Encoding encoding : {Encoding::Xcdr1, Encoding::Xcdr2}) {
    for (std::size_t length = 0; length <= 64; ++length) {
      const std::string robot(length, 'r');
      const auto bytes = serialize(*joint_state(robot, 1000 + length), encoding);
      contract::JointStateStamp stamp;
      ASSERT_TRUE(contract::peek_joint_state(bytes, stamp)) << length;
      EXPECT_EQ(stamp.robot_id, robot);
      EXPECT_EQ(stamp.sequence_number, 1000 + length);
      // The rest decodes to the same values: the peek read the right offsets.
      Sample<fivebar_JointState> decoded;
      ASSERT_TRUE(deserialize(bytes, decoded));
      EXPECT_EQ(decoded->sequence_number, stamp.sequence_number);
      EXPECT_EQ(decoded->position[1], -7.5);
    }
  }
  contract::JointStateStamp stamp;
  const auto bytes = serialize(*joint_state("sim", 7));
  EXPECT_FALSE(contract::peek_joint_state(std::span(bytes).first(10), stamp));
  auto no_nul = bytes;
  no_nul[4 + 4 + 3] = std::byte{'x'};
  EXPECT_FALSE(contract::peek_joint_state(no_nul, stamp));
}

TEST(Serialized, ReaderTakesTheBytesAWriterPutOnTheWireAndWriterSendsThemBack) {
  Participant participant(kDomain);
  const TopicEntry& entry = *contract::find_topic(fivebar_topic_names_JOINT_STATE);
  UntypedTopic untyped(participant, entry);
  Topic<fivebar_JointState> typed(participant, fivebar_topic_names_JOINT_STATE);
  const Publisher live(participant);
  const Publisher replay(participant, {"replay"});
  const Subscriber replay_subscriber(participant, {"replay"});
  Writer<fivebar_JointState> writer(live, typed, writer_qos(Profile::State));
  SerializedReader raw(participant, untyped, reader_qos(Profile::State).keep_all());
  SerializedWriter raw_writer(replay, untyped, writer_qos(Profile::State));
  Reader<fivebar_JointState> replayed(replay_subscriber, typed,
                                      reader_qos(Profile::State).keep_all());
  ASSERT_TRUE(writer.wait_for_readers(1, kWait));
  ASSERT_TRUE(replayed.wait_for_writers(1, kWait));
  EXPECT_EQ(raw_writer.matched(), 1u);  // the live raw reader is in the default partition only

  std::vector<std::vector<std::byte>> taken;
  for (std::uint64_t i = 1; i <= 100; ++i)
    ASSERT_EQ(writer.write(*joint_state("sim", i)), Retcode::Ok);
  auto keep = [&](SerializedView bytes, const dds_sample_info_t&) {
    taken.emplace_back(bytes.begin(), bytes.end());
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (taken.size() < 100 && std::chrono::steady_clock::now() < deadline) {
    if (raw.take(keep).count == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(taken.size(), 100u);
  EXPECT_EQ(raw.losses().total(), 0u);
  for (std::uint64_t i = 1; i <= 100; ++i) {
    // Cyclone 0.10 sends the contract's final types as XCDR1 in the host's byte order.
    EXPECT_EQ(taken[i - 1], serialize(*joint_state("sim", i))) << i;
  }

  for (const auto& bytes : taken) ASSERT_EQ(raw_writer.write(bytes), Retcode::Ok);
  const std::vector<std::byte> garbage(12, std::byte{0x5a});
  EXPECT_NE(raw_writer.write(garbage), Retcode::Ok);
  EXPECT_EQ(raw_writer.write(std::span(garbage).first(2)), Retcode::BadParameter);
  SampleBuffer<fivebar_JointState> buffer(128);
  std::uint64_t next = 1;
  while (next <= 100 && replayed.wait_for_data(kWait)) {
    replayed.take(buffer);
    for (std::size_t i = 0; i < buffer.size(); ++i) {
      ASSERT_TRUE(buffer.valid(i));
      EXPECT_EQ(buffer[i].sequence_number, next++);
      EXPECT_EQ(view(buffer[i].robot_id), "sim");
      EXPECT_EQ(buffer[i].position[0], 1.25);
    }
  }
  EXPECT_EQ(next, 101u);
}

TEST(Serialized, MatchedWriterQosIsDescribed) {
  Participant participant(kDomain);
  UntypedTopic topic(participant, *contract::find_topic(fivebar_topic_names_EXECUTION_STATUS));
  SerializedReader reader(participant, topic, reader_qos(Profile::State).keep_all());
  const Publisher replay(participant, {"replay", "other"});
  const Subscriber both(participant, {"replay"});
  SerializedReader replay_reader(both, topic, reader_qos(Profile::State));
  SerializedWriter writer(replay, topic, writer_qos(Profile::State));
  ASSERT_TRUE(detail::wait_until([&] { return replay_reader.matched() == 1; }, kWait));
  const auto texts = matched_writer_qos(replay_reader.handle());
  ASSERT_EQ(texts.size(), 1u);
  EXPECT_EQ(texts[0],
            "reliability: reliable 1 s, durability: volatile, history: keep_last 1, "
            "liveliness: automatic 1 s, partitions: [replay,other]");
  EXPECT_TRUE(matched_writer_qos(reader.handle()).empty());
}

TEST(Catalog, NamesEveryTopicOnceAndMarksTheCommands) {
  std::set<std::string_view> names;
  std::set<std::string_view> commands;
  for (const TopicEntry& entry : contract::topic_catalog()) {
    EXPECT_TRUE(names.insert(entry.name).second) << entry.name;
    EXPECT_EQ(entry.type_name, entry.descriptor->m_typename);
    if (entry.command) commands.insert(entry.name);
  }
  EXPECT_EQ(names.size(), 16u);
  EXPECT_EQ(commands,
            (std::set<std::string_view>{
                fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_OBSTACLE_COMMAND,
                fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_LOGGER_COMMAND}));
  ASSERT_NE(contract::find_topic(fivebar_topic_names_JOINT_STATE_MONITOR), nullptr);
  EXPECT_EQ(contract::find_topic(fivebar_topic_names_JOINT_STATE_MONITOR)->profile,
            Profile::Telemetry);
  EXPECT_EQ(contract::find_topic("fivebar/no_such_topic"), nullptr);
}

}  // namespace
}  // namespace fivebar::dds
