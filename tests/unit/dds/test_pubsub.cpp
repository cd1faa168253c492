#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "dds_test_support.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/domain.hpp"
#include "fivebar/dds/topic.hpp"

namespace fivebar::dds {
namespace {

constexpr dds_duration_t kWait = DDS_SECS(5);

/// A string of exactly n characters.
std::string text(std::size_t n, char c = 'x') {
  return std::string(n, c);
}

/// Writes one sample filled by fill on a fresh topic, takes it on a reader and runs expect on it.
template <Message T>
void round_trip(dds_domainid_t domain, const std::function<void(T&)>& fill,
                const std::function<void(const T&)>& expect) {
  Participant participant(domain);
  Topic<T> topic(participant, "fivebar/test_round_trip");
  Writer<T> writer(participant, topic, writer_qos(Profile::Command));
  Reader<T> reader(participant, topic, reader_qos(Profile::Command));
  ASSERT_TRUE(writer.wait_for_readers(1, kWait));
  Sample<T> sent;
  fill(*sent);
  ASSERT_EQ(writer.write(*sent), Retcode::Ok);
  SampleBuffer<T> buffer(4);
  ASSERT_TRUE(reader.wait_for_data(kWait));
  ASSERT_EQ(reader.take(buffer).count, 1u);
  ASSERT_TRUE(buffer.valid(0));
  expect(buffer[0]);
}

TEST(DdsPubSub, PlanRequestAndResponseRoundTripAtTheirBounds) {
  round_trip<fivebar_PlanRequest>(
      test::domain(1),
      [](fivebar_PlanRequest& r) {
        assign_string(r.client_id, text(64, 'c'), "client_id");
        r.request_id = 0xFFFF'FFFF'FFFF'FFFFull;
        assign_string(r.robot_id, text(64, 'r'), "robot_id");
        r.goal = {0.1, -0.25};
        r.goal_mode = fivebar_WM_PLUS_MINUS;
        r.method = fivebar_METHOD_NLP_FIXED;
        r.limits.max_torque[0] = 20.0;
        r.limits.max_torque[1] = 18.0;
        resize(r.cartesian_path, 1000);
        for (std::uint32_t i = 0; i < 1000; ++i)
          r.cartesian_path._buffer[i] = {i * 1e-3, -i * 1e-3};
        r.timeout = 2.5;
      },
      [](const fivebar_PlanRequest& r) {
        EXPECT_EQ(view(r.client_id), text(64, 'c'));
        EXPECT_EQ(r.request_id, 0xFFFF'FFFF'FFFF'FFFFull);
        EXPECT_EQ(view(r.robot_id), text(64, 'r'));
        EXPECT_EQ(r.goal.y, -0.25);
        EXPECT_EQ(r.goal_mode, fivebar_WM_PLUS_MINUS);
        EXPECT_EQ(r.method, fivebar_METHOD_NLP_FIXED);
        EXPECT_EQ(r.limits.max_torque[0], 20.0);
        EXPECT_EQ(r.limits.max_torque[1], 18.0);
        ASSERT_EQ(r.cartesian_path._length, 1000u);
        EXPECT_EQ(r.cartesian_path._buffer[999].x, 0.999);
        EXPECT_EQ(r.timeout, 2.5);
      });
  round_trip<fivebar_PlanResponse>(
      test::domain(1),
      [](fivebar_PlanResponse& r) {
        assign_string(r.client_id, "c1", "client_id");
        r.request_id = 7;
        r.status = fivebar_PLAN_BUSY;
        assign_string(r.message, text(512, 'm'), "message");
        resize(r.points, 300);
        r.points._buffer[299].time_from_start = 0.299;
        r.points._buffer[299].effort[1] = -19.5;
      },
      [](const fivebar_PlanResponse& r) {
        EXPECT_EQ(r.status, fivebar_PLAN_BUSY);
        EXPECT_EQ(view(r.message), text(512, 'm'));
        ASSERT_EQ(r.points._length, 300u);
        EXPECT_EQ(r.points._buffer[299].time_from_start, 0.299);
        EXPECT_EQ(r.points._buffer[299].effort[1], -19.5);
      });
}

TEST(DdsPubSub, EnvironmentTypesRoundTrip) {
  round_trip<fivebar_RobotDescription>(
      test::domain(2),
      [](fivebar_RobotDescription& d) {
        assign_string(d.robot_id, "dextar", "robot_id");
        d.proximal_length[1] = 0.23;
        d.planning.max_jerk = 60000.0;
        resize(d.working_modes, 4);
        d.working_modes._buffer[3] = fivebar_WM_PLUS_PLUS;
        assign_string(d.content_hash, text(64, 'f'), "content_hash");
      },
      [](const fivebar_RobotDescription& d) {
        EXPECT_EQ(view(d.robot_id), "dextar");
        EXPECT_EQ(d.proximal_length[1], 0.23);
        EXPECT_EQ(d.planning.max_jerk, 60000.0);
        ASSERT_EQ(d.working_modes._length, 4u);
        EXPECT_EQ(d.working_modes._buffer[3], fivebar_WM_PLUS_PLUS);
      });
  round_trip<fivebar_ObstacleCommand>(
      test::domain(2),
      [](fivebar_ObstacleCommand& c) {
        assign_string(c.client_id, "cli", "client_id");
        c.request_id = 3;
        c.action = fivebar_OBSTACLES_REPLACE;
        resize(c.obstacles, 256);
        fivebar_Obstacle& last = c.obstacles._buffer[255];
        last.shape = fivebar_SHAPE_POLYGON;
        resize(last.vertices, 64);
        last.vertices._buffer[63] = {0.3, 0.2};
      },
      [](const fivebar_ObstacleCommand& c) {
        ASSERT_EQ(c.obstacles._length, 256u);
        const fivebar_Obstacle& last = c.obstacles._buffer[255];
        EXPECT_EQ(last.shape, fivebar_SHAPE_POLYGON);
        ASSERT_EQ(last.vertices._length, 64u);
        EXPECT_EQ(last.vertices._buffer[63].y, 0.2);
      });
  round_trip<fivebar_ObstacleReply>(
      test::domain(2),
      [](fivebar_ObstacleReply& r) {
        r.accepted = false;
        assign_string(r.reason, "obstacle 3: radius must be positive", "reason");
        r.environment_version = 9;
      },
      [](const fivebar_ObstacleReply& r) {
        EXPECT_FALSE(r.accepted);
        EXPECT_EQ(view(r.reason), "obstacle 3: radius must be positive");
        EXPECT_EQ(r.environment_version, 9u);
      });
  round_trip<fivebar_ObstacleSet>(
      test::domain(2),
      [](fivebar_ObstacleSet& s) {
        resize(s.obstacles, 2);
        s.obstacles._buffer[1].radius = 0.05;
      },
      [](const fivebar_ObstacleSet& s) {
        ASSERT_EQ(s.obstacles._length, 2u);
        EXPECT_EQ(s.obstacles._buffer[1].radius, 0.05);
      });
  // A 720 x 720 map (0.5 deg cells) is fragmented on the wire and comes back whole.
  round_trip<fivebar_JointSpaceMap>(
      test::domain(2),
      [](fivebar_JointSpaceMap& m) {
        m.size[0] = m.size[1] = 720;
        resize(m.states, 720 * 720);
        for (std::uint32_t i = 0; i < m.states._length; ++i)
          m.states._buffer[i] = static_cast<std::uint8_t>(i % 5);
        resize(m.boxes, 3000);
        m.boxes._buffer[2999].upper[1] = 720;
        resize(m.adjacency, 8000);
        m.adjacency._buffer[7999] = 2999;
      },
      [](const fivebar_JointSpaceMap& m) {
        ASSERT_EQ(m.states._length, 720u * 720u);
        EXPECT_EQ(m.states._buffer[720 * 720 - 1], (720 * 720 - 1) % 5);
        ASSERT_EQ(m.boxes._length, 3000u);
        EXPECT_EQ(m.boxes._buffer[2999].upper[1], 720u);
        EXPECT_EQ(m.adjacency._buffer[7999], 2999u);
      });
}

TEST(DdsPubSub, ExecutionTypesRoundTrip) {
  round_trip<fivebar_ExecutionCommand>(
      test::domain(3),
      [](fivebar_ExecutionCommand& c) {
        c.command_id = 11;
        c.kind = fivebar_COMMAND_EXECUTE;
        c.preempt = true;
        resize(c.points, 1000);
        c.points._buffer[999].position[0] = 6.5;  // multi-turn
      },
      [](const fivebar_ExecutionCommand& c) {
        EXPECT_EQ(c.command_id, 11u);
        EXPECT_TRUE(c.preempt);
        ASSERT_EQ(c.points._length, 1000u);
        EXPECT_EQ(c.points._buffer[999].position[0], 6.5);
      });
  round_trip<fivebar_ExecutionAck>(
      test::domain(3),
      [](fivebar_ExecutionAck& a) {
        a.accepted = true;
        a.command_id = 4;
      },
      [](const fivebar_ExecutionAck& a) {
        EXPECT_TRUE(a.accepted);
        EXPECT_EQ(a.command_id, 4u);
      });
  round_trip<fivebar_ExecutionStatus>(
      test::domain(3),
      [](fivebar_ExecutionStatus& s) {
        s.state = fivebar_STATE_FAULT;
        s.last_result = fivebar_RESULT_FAULT;
        s.timing.overruns = 17;
        s.max_tracking_error[1] = 0.012;
      },
      [](const fivebar_ExecutionStatus& s) {
        EXPECT_EQ(s.state, fivebar_STATE_FAULT);
        EXPECT_EQ(s.last_result, fivebar_RESULT_FAULT);
        EXPECT_EQ(s.timing.overruns, 17u);
        EXPECT_EQ(s.max_tracking_error[1], 0.012);
      });
  round_trip<fivebar_JointState>(
      test::domain(3),
      [](fivebar_JointState& j) {
        j.sequence_number = 123456789;
        j.effort[0] = -60.6;
        j.state = fivebar_STATE_HOLDING;
        j.working_mode = fivebar_WM_MINUS_PLUS;
      },
      [](const fivebar_JointState& j) {
        EXPECT_EQ(j.sequence_number, 123456789u);
        EXPECT_EQ(j.effort[0], -60.6);
        EXPECT_EQ(j.state, fivebar_STATE_HOLDING);
        EXPECT_EQ(j.working_mode, fivebar_WM_MINUS_PLUS);
      });
}

TEST(DdsPubSub, StatusAndLoggerTypesRoundTrip) {
  round_trip<fivebar_ServiceStatus>(
      test::domain(4),
      [](fivebar_ServiceStatus& s) {
        assign_string(s.service_name, "fivebar-plannerd", "service_name");
        s.state = fivebar_SERVICE_DEGRADED;
        s.load = 0.75;
        assign_string(s.message, text(256), "message");
      },
      [](const fivebar_ServiceStatus& s) {
        EXPECT_EQ(view(s.service_name), "fivebar-plannerd");
        EXPECT_EQ(s.state, fivebar_SERVICE_DEGRADED);
        EXPECT_EQ(s.load, 0.75);
        EXPECT_EQ(view(s.message), text(256));
      });
  round_trip<fivebar_LoggerCommand>(
      test::domain(4),
      [](fivebar_LoggerCommand& c) {
        c.action = fivebar_LOGGER_SPLIT;
        resize(c.topic_names, 64);
        assign_string(c.topic_names._buffer[63], text(128, 't'), "topic_names");
      },
      [](const fivebar_LoggerCommand& c) {
        EXPECT_EQ(c.action, fivebar_LOGGER_SPLIT);
        ASSERT_EQ(c.topic_names._length, 64u);
        EXPECT_EQ(std::string(c.topic_names._buffer[63]), text(128, 't'));
      });
  round_trip<fivebar_LoggerReply>(
      test::domain(4),
      [](fivebar_LoggerReply& r) { assign_string(r.file_name, "run-1.db3", "file_name"); },
      [](const fivebar_LoggerReply& r) { EXPECT_EQ(view(r.file_name), "run-1.db3"); });
  round_trip<fivebar_LoggerStatus>(
      test::domain(4),
      [](fivebar_LoggerStatus& s) {
        s.state = fivebar_LOGGER_RECORDING;
        resize(s.topics, 64);
        assign_string(s.topics._buffer[63].topic_name, "fivebar/joint_state", "topic_name");
        s.topics._buffer[63].lost = 2;
      },
      [](const fivebar_LoggerStatus& s) {
        ASSERT_EQ(s.topics._length, 64u);
        EXPECT_EQ(view(s.topics._buffer[63].topic_name), "fivebar/joint_state");
        EXPECT_EQ(s.topics._buffer[63].lost, 2u);
      });
}

TEST(DdsPubSub, BoundedStringOverflowIsRejectedAtTheEdge) {
  fivebar_PlanRequest request{};
  EXPECT_TRUE(set_string(request.client_id, text(64)));
  EXPECT_FALSE(set_string(request.client_id, text(65, 'y')));
  EXPECT_EQ(view(request.client_id), text(64));  // unchanged
  EXPECT_FALSE(set_string(request.client_id, std::string("a\0b", 3)));
  try {
    assign_string(request.robot_id, text(100), "robot_id");
    FAIL();
  } catch (const UsageError& error) {
    EXPECT_NE(std::string(error.what()).find("robot_id: 100 characters do not fit its bound of 64"),
              std::string::npos)
        << error.what();
  }
  EXPECT_EQ(view(request.robot_id), "");
}

// Found by the asan stage (UBSan): set_string of an empty, null view (Heartbeat::set_state's
// default message) passed the null pointer to memcpy, which is undefined behaviour.
TEST(DdsPubSub, SetStringOfAnEmptyNullViewClearsTheField) {
  fivebar_PlanRequest request{};
  ASSERT_TRUE(set_string(request.client_id, "old"));
  EXPECT_TRUE(set_string(request.client_id, std::string_view{}));
  EXPECT_EQ(view(request.client_id), "");
}

TEST(DdsPubSub, BoundedSequenceOverflowIsRefusedByTheWriter) {
  Participant participant(test::domain(5));
  Topic<fivebar_LoggerCommand> topic(participant, "fivebar/test_bounds");
  Writer<fivebar_LoggerCommand> writer(participant, topic, writer_qos(Profile::Command));
  Sample<fivebar_LoggerCommand> command;
  resize(command->topic_names, 65);  // bound is 64
  for (auto& name : elements(command->topic_names)) assign_string(name, "t", "topic_names");
  EXPECT_NE(writer.write(*command), Retcode::Ok);
  EXPECT_THROW(writer.write_or_throw(*command), Error);
  command->topic_names._length = 64;  // at the bound
  EXPECT_EQ(writer.write(*command), Retcode::Ok);
}

TEST(DdsPubSub, TakeIntoPreallocatedBufferReusesItsMemory) {
  Participant participant(test::domain(6));
  Topic<fivebar_PlanResponse> topic(participant, "fivebar/test_reuse");
  Writer<fivebar_PlanResponse> writer(participant, topic, writer_qos(Profile::State));
  Reader<fivebar_PlanResponse> reader(participant, topic, reader_qos(Profile::State));
  ASSERT_TRUE(writer.wait_for_readers(1, kWait));
  SampleBuffer<fivebar_PlanResponse> buffer(1);
  Sample<fivebar_PlanResponse> sent;
  resize(sent->points, 500);
  const fivebar_TrajectoryPoint* first_buffer = nullptr;
  for (int round = 0; round < 5; ++round) {
    sent->request_id = static_cast<std::uint64_t>(round);
    sent->points._buffer[0].time_from_start = round;
    sent->points._length = static_cast<std::uint32_t>(500 - round);  // shrinking: fits the buffer
    ASSERT_EQ(writer.write(*sent), Retcode::Ok);
    ASSERT_TRUE(reader.wait_for_data(kWait));
    ASSERT_EQ(reader.take(buffer).count, 1u);
    ASSERT_EQ(buffer[0].points._length, static_cast<std::uint32_t>(500 - round));
    EXPECT_EQ(buffer[0].points._buffer[0].time_from_start, round);
    if (round == 0) first_buffer = buffer[0].points._buffer;
    EXPECT_EQ(buffer[0].points._buffer, first_buffer) << "round " << round << " reallocated";
  }
}

TEST(DdsPubSub, LoanedTakeSeesTheSamples) {
  Participant participant(test::domain(7));
  Topic<fivebar_JointState> topic(participant, "fivebar/test_loan");
  Writer<fivebar_JointState> writer(participant, topic, writer_qos(Profile::State));
  Reader<fivebar_JointState> reader(participant, topic, reader_qos(Profile::State).keep_last(100));
  ASSERT_TRUE(writer.wait_for_readers(1, kWait));
  fivebar_JointState state{};
  for (std::uint64_t i = 1; i <= 10; ++i) {
    state.sequence_number = i;
    ASSERT_EQ(writer.write(state), Retcode::Ok);
  }
  std::uint64_t last = 0;
  std::size_t seen = 0;
  for (int tries = 0; tries < 50 && seen < 10; ++tries) {
    if (!reader.wait_for_data(kWait)) break;
    auto loan = reader.take_loan<4>();
    for (std::size_t i = 0; i < loan.size(); ++i) {
      EXPECT_EQ(loan[i].sequence_number, last + 1);  // in order, none lost
      last = loan[i].sequence_number;
      ++seen;
    }
  }
  EXPECT_EQ(seen, 10u);
}

TEST(DdsPubSub, DurableLateJoinerGetsTheLastSample) {
  Participant publisher_side(test::domain(8));
  Topic<fivebar_JointSpaceMap> topic(publisher_side, "fivebar/joint_space_map");
  Writer<fivebar_JointSpaceMap> writer(publisher_side, topic, writer_qos(Profile::Durable));
  Sample<fivebar_JointSpaceMap> map;
  assign_string(map->robot_id, "dextar", "robot_id");
  for (std::uint64_t version = 1; version <= 3; ++version) {
    map->environment_version = version;
    ASSERT_EQ(writer.write(*map), Retcode::Ok);
  }
  // A participant that appears afterwards.
  Participant late(test::domain(8));
  Topic<fivebar_JointSpaceMap> late_topic(late, "fivebar/joint_space_map");
  Reader<fivebar_JointSpaceMap> reader(late, late_topic, reader_qos(Profile::Durable));
  SampleBuffer<fivebar_JointSpaceMap> buffer(4);
  ASSERT_TRUE(reader.wait_for_data(kWait));
  ASSERT_EQ(reader.take(buffer).count, 1u);
  EXPECT_EQ(view(buffer[0].robot_id), "dextar");
  EXPECT_EQ(buffer[0].environment_version, 3u);
}

TEST(DdsPubSub, VolatileLateJoinerGetsNothingOld) {
  Participant participant(test::domain(9));
  Topic<fivebar_JointState> topic(participant, "fivebar/joint_state");
  Writer<fivebar_JointState> writer(participant, topic, writer_qos(Profile::State));
  fivebar_JointState state{};
  ASSERT_EQ(writer.write(state), Retcode::Ok);
  Reader<fivebar_JointState> reader(participant, topic, reader_qos(Profile::State));
  ASSERT_TRUE(writer.wait_for_readers(1, kWait));
  EXPECT_FALSE(reader.wait_for_data(DDS_MSECS(200)));
}

TEST(DdsPubSub, PartitionsIsolate) {
  Participant participant(test::domain(10));
  Topic<fivebar_JointState> topic(participant, "fivebar/joint_state");
  Publisher replay(participant, {"replay"});
  Writer<fivebar_JointState> replay_writer(replay, topic, writer_qos(Profile::State));
  Subscriber live(participant);
  Subscriber watching_replay(participant, {"replay"});
  Reader<fivebar_JointState> live_reader(live, topic, reader_qos(Profile::State));
  Reader<fivebar_JointState> replay_reader(watching_replay, topic, reader_qos(Profile::State));
  ASSERT_TRUE(replay_writer.wait_for_readers(1, kWait));
  EXPECT_EQ(live_reader.matched(), 0u);
  fivebar_JointState state{};
  state.sequence_number = 42;
  ASSERT_EQ(replay_writer.write(state), Retcode::Ok);
  SampleBuffer<fivebar_JointState> buffer(2);
  ASSERT_TRUE(replay_reader.wait_for_data(kWait));
  ASSERT_EQ(replay_reader.take(buffer).count, 1u);
  EXPECT_EQ(buffer[0].sequence_number, 42u);
  EXPECT_FALSE(live_reader.wait_for_data(DDS_MSECS(200)));
}

TEST(DdsPubSub, OwnersDeleteEverythingTheyCreate) {
  Participant participant(test::domain(11));
  const std::size_t before = participant.child_count();
  {
    Topic<fivebar_PlanRequest> topic(participant, "fivebar/test_raii");
    Publisher publisher(participant, {"a", "b"});
    Subscriber subscriber(participant);
    Writer<fivebar_PlanRequest> writer(publisher, topic, writer_qos(Profile::Command));
    Reader<fivebar_PlanRequest> reader(subscriber, topic, reader_qos(Profile::Command));
    WaitSet waitset(participant);
    GuardCondition guard(participant);
    waitset.attach(guard, 1);
    EXPECT_GT(participant.child_count(), before + 5);
    Writer<fivebar_PlanRequest> moved = std::move(writer);
    EXPECT_FALSE(writer);
    EXPECT_TRUE(moved);
  }
  EXPECT_EQ(participant.child_count(), before);
}

TEST(DdsPubSub, WaitSetWakesOnGuardCondition) {
  Participant participant(test::domain(12));
  WaitSet waitset(participant);
  GuardCondition guard(participant);
  waitset.attach(guard, 7);
  dds_attach_t triggered[2] = {};
  EXPECT_EQ(waitset.wait(triggered, DDS_MSECS(10)), 0);
  guard.trigger();
  ASSERT_EQ(waitset.wait(triggered, DDS_SECS(1)), 1);
  EXPECT_EQ(triggered[0], 7);
  EXPECT_TRUE(guard.take());
  EXPECT_FALSE(guard.take());
}

TEST(DdsPubSub, BadSetupThrowsTypedErrorsWithContext) {
  EXPECT_THROW(Participant(static_cast<dds_domainid_t>(100000)), Error);
  Participant participant(test::domain(13));
  try {
    Topic<fivebar_PlanRequest> topic(participant, "bad name with spaces*");
    FAIL();
  } catch (const Error& error) {
    EXPECT_EQ(error.code(), Retcode::BadParameter);
    EXPECT_NE(std::string(error.what())
                  .find("create topic 'bad name with spaces*' of type fivebar_PlanRequest"),
              std::string::npos)
        << error.what();
  }
  EXPECT_THROW(static_cast<void>(Qos().keep_last(0)), UsageError);
  EXPECT_THROW(SampleBuffer<fivebar_JointState>(0), UsageError);
}

TEST(DdsDomain, ConfigFromEnvironmentChecksIdAndFile) {
  const DomainConfig config = DomainConfig::from_environment(17);
  EXPECT_EQ(config.domain_id, 17u);
  EXPECT_NE(config.config_uri.find("loopback.xml"), std::string::npos);
  EXPECT_NE(config.describe().find("domain 17"), std::string::npos);
  EXPECT_EQ(DomainConfig::from_environment().domain_id, 0u);
  EXPECT_THROW(DomainConfig::from_environment(-1), UsageError);
  EXPECT_THROW(DomainConfig::from_environment(233), UsageError);
  DomainConfig missing{3, "file:///nonexistent/cyclone.xml"};
  try {
    missing.validate();
    FAIL();
  } catch (const UsageError& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/cyclone.xml"), std::string::npos);
  }
  DomainConfig inline_xml{3, "<CycloneDDS/>"};
  EXPECT_NO_THROW(inline_xml.validate());
}

}  // namespace
}  // namespace fivebar::dds
