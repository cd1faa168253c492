// The drives behind their interface: the simulated plant as a drive, the playback of a recorded
// run (its counters, its times, its end), and a run read from log files the recorder wrote.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "fivebar/contract/types.hpp"
#include "fivebar/control/encoder.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/drives/recorded_run.hpp"
#include "fivebar/drives/simulated_drive.hpp"
#include "fivebar/recorder/log_writer.hpp"
#include "fivebar/topics.h"

namespace fivebar::drives {
namespace {

using kinematics::Joints;
using sim::PlantOptions;

constexpr double kDeg = std::numbers::pi / 180.0;
const Joints kHome(106.378 * kDeg, 73.622 * kDeg);  ///< (0, 330) mm in the -+ mode

TEST(SimulatedDrive, ReadsThePlantsEncodersAndEachWriteAdvancesItByThePeriod) {
  PlantOptions options;
  options.counts_per_turn = 4096;
  options.counter_offset = {7, 9};
  SimulatedDrive drive(model::dextar(), options, kHome);
  EXPECT_EQ(drive.encoders()[1].counts_per_turn, 4096);
  EXPECT_EQ(drive.encoders()[1].zero_count, 9u);
  DriveState state;
  ASSERT_TRUE(drive.read(state).ok());
  EXPECT_EQ(state.time, 0.0);
  control::EncoderDecoder decoder(drive.encoders()[0]);
  EXPECT_NEAR(decoder.update(state.counts[0]), kHome[0], decoder.resolution());

  EXPECT_FALSE(drive.enabled());
  ASSERT_TRUE(drive.write({Vec2(5.0, 0.0), 0.01}).ok());  // off: the torque goes nowhere
  EXPECT_EQ(drive.plant().velocity(), Vec2::Zero());
  EXPECT_NEAR(drive.time(), 0.01, 1e-15);
  ASSERT_TRUE(drive.enable().ok());
  EXPECT_TRUE(drive.enabled());
  ASSERT_TRUE(drive.write({Vec2(5.0, 0.0), 0.01}).ok());
  EXPECT_NEAR(drive.time(), 0.02, 1e-15);
  EXPECT_GT(drive.plant().velocity()[0], 0.0);
  ASSERT_TRUE(drive.read(state).ok());
  EXPECT_EQ(state.time, drive.time());
  EXPECT_GT(decoder.update(state.counts[0]), kHome[0]);
  ASSERT_TRUE(drive.disable().ok());
  EXPECT_EQ(drive.plant().applied_torque(), Vec2::Zero());
}

TEST(SimulatedDrive, ANonFiniteTorqueIsRejectedWithZeroTorqueWhileThePlantMovesOn) {
  SimulatedDrive drive(model::dextar(), PlantOptions{}, kHome);
  ASSERT_TRUE(drive.enable().ok());
  const DriveStatus status = drive.write({Vec2(std::nan(""), 1.0), 0.001});
  EXPECT_EQ(status.code, DriveCode::Rejected);
  EXPECT_EQ(status.message(),
            "simulated plant: torque command or duration is not a finite number: ignored");
  EXPECT_EQ(drive.plant().applied_torque(), Vec2::Zero());
  EXPECT_NEAR(drive.time(), 0.001, 1e-15);
}

TEST(DriveStatus, AMessageLongerThanItsBufferIsCut) {
  const std::string long_text(200, 'x');
  const DriveStatus status = DriveStatus::failure(DriveCode::Fault, "%s", long_text.c_str());
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.message(), long_text.substr(0, DriveStatus::kMessageSize - 1));
  EXPECT_TRUE(DriveStatus{}.ok());
  EXPECT_EQ(DriveStatus{}.message(), "");
}

/// A 12-bit counter (wraps every 4096 counts, a third of a turn at 12288 counts/turn).
constexpr control::EncoderConfig kNarrow{12288, 12, 100};

/// Angle [rad] of `count` counts of kNarrow.
double at_count(std::int64_t count) {
  return static_cast<double>(count) * 2.0 * std::numbers::pi /
         static_cast<double>(kNarrow.counts_per_turn);
}

TEST(PlaybackDrive, ReadsEachRecordedSampleAtItsTimeAndFaultsPastTheLast) {
  // Negative, and on across the counter's wrap (less than half its range per sample).
  const RecordedRun run{"dextar",
                        "test",
                        {{0.0, Joints(at_count(-5), at_count(1500))},
                         {0.0011, Joints(at_count(1000), at_count(3400))},
                         {0.0019, Joints(at_count(2500), at_count(5300))}}};
  PlaybackDrive drive(run, {kNarrow, kNarrow});
  EXPECT_EQ(drive.size(), 3u);
  EXPECT_EQ(drive.encoders()[0].counter_bits, 12);
  std::array<control::EncoderDecoder, 2> decoders{control::EncoderDecoder(kNarrow),
                                                  control::EncoderDecoder(kNarrow)};
  DriveState state;
  for (const RecordedSample& sample : run.samples) {
    EXPECT_EQ(drive.time(), sample.time);
    ASSERT_TRUE(drive.read(state).ok());
    EXPECT_EQ(state.time, sample.time);
    for (std::size_t j = 0; j < 2; ++j) {
      EXPECT_LT(state.counts[j], 4096u);
      EXPECT_NEAR(decoders[j].update(state.counts[j]), sample.position[static_cast<int>(j)], 1e-12);
    }
    ASSERT_TRUE(drive.write({Vec2(1.0, -1.0), 0.001}).ok());
  }
  const DriveState last = state;
  const DriveStatus ended = drive.read(state);
  EXPECT_EQ(ended.code, DriveCode::Fault);
  EXPECT_EQ(ended.message(), "playback: the recorded run ended after 3 samples (0.002 s)");
  EXPECT_EQ(state.counts, last.counts);  // left as it was
  EXPECT_EQ(drive.time(), 0.0019);
  EXPECT_EQ(drive.write({Vec2(std::nan(""), 0.0), 0.001}).code, DriveCode::Rejected);
  EXPECT_FALSE(drive.enabled());
  ASSERT_TRUE(drive.enable().ok());
  EXPECT_TRUE(drive.enabled());
  ASSERT_TRUE(drive.disable().ok());
  EXPECT_FALSE(drive.enabled());
}

TEST(PlaybackDrive, RefusesARunItCannotPlay) {
  const auto refused = [](std::vector<RecordedSample> samples, control::EncoderConfig encoder) {
    EXPECT_THROW(PlaybackDrive({"dextar", "test", std::move(samples)}, {encoder, encoder}),
                 std::invalid_argument);
  };
  const control::EncoderConfig good;
  refused({}, good);
  refused({{0.1, kHome}}, good);                      // not from 0
  refused({{0.0, kHome}, {0.0, kHome}}, good);        // time does not increase
  refused({{0.0, Joints(std::nan(""), 0.0)}}, good);  // not finite
  refused({{0.0, kHome}}, {good.counts_per_turn, 40, 0});
}

/// JointState bytes of `robot` as execd writes them.
std::vector<std::byte> joint_state(const std::string& robot, std::uint64_t sequence, double stamp,
                                   const Joints& q) {
  fivebar_JointState state{};
  static_cast<void>(dds::set_string(state.robot_id, robot));
  state.sequence_number = sequence;
  state.stamp = stamp;
  state.position[0] = q[0];
  state.position[1] = q[1];
  return dds::serialize(state);
}

TEST(RecordedRun, IsReadFromTheJointStatesOfOneRobotInALogOfEitherFormat) {
  for (const auto format : {recorder::LogFormat::Mcap, recorder::LogFormat::Sqlite}) {
    const auto file = std::filesystem::temp_directory_path() /
                      ("fivebar_recorded_run_" + std::to_string(::getpid()) + "." +
                       std::string(recorder::format_name(format)));
    std::filesystem::remove(file);
    {
      recorder::LogWriter writer(file, {}, format);
      writer.add_topic(1, {fivebar_topic_names_JOINT_STATE, "fivebar::JointState", "cdr", ""});
      writer.add_topic(2,
                       {fivebar_topic_names_JOINT_STATE_MONITOR, "fivebar::JointState", "cdr", ""});
      recorder::Batch batch;
      const auto add = [&](std::int64_t topic, const std::vector<std::byte>& bytes) {
        batch.add(topic, static_cast<std::int64_t>(batch.size()) + 1, bytes);
      };
      add(1, joint_state("rp5ah", 0, 5.0, Joints(9.0, 9.0)));  // another robot
      add(1, joint_state("dextar", 40, 100.0, kHome));
      add(2, joint_state("dextar", 41, 100.001, Joints(8.0, 8.0)));  // the monitor: not taken
      add(1, joint_state("dextar", 41, 100.001, kHome + Joints(0.001, 0.0)));
      add(1, joint_state("dextar", 41, 100.001, kHome + Joints(0.001, 0.0)));     // a repeat
      add(1, joint_state("dextar", 43, 100.003, kHome + Joints(0.003, -0.002)));  // after a gap
      writer.commit(batch);
      writer.close();
    }
    const recorder::LogReader log(file);
    const RecordedRun run = read_recorded_run(log, "dextar");
    EXPECT_EQ(run.robot_id, "dextar");
    EXPECT_EQ(run.source, file.string());
    ASSERT_EQ(run.samples.size(), 3u) << recorder::format_name(format);
    EXPECT_EQ(run.samples[0].time, 0.0);
    EXPECT_NEAR(run.samples[1].time, 0.001, 1e-9);
    EXPECT_NEAR(run.samples[2].time, 0.003, 1e-9);
    EXPECT_EQ(run.samples[2].position, kHome + Joints(0.003, -0.002));
    EXPECT_NO_THROW(run.validate());
    try {
      static_cast<void>(read_recorded_run(log, "absent"));
      ADD_FAILURE() << "a robot without joint states was read";
    } catch (const recorder::RecorderError& error) {
      EXPECT_EQ(std::string(error.what()),
                file.string() + ": no joint states of robot 'absent' on fivebar/joint_state");
    }
    std::filesystem::remove(file);
  }
}

}  // namespace
}  // namespace fivebar::drives
