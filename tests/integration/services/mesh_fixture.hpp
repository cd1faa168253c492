#pragma once

// Shared parts of the service integration tests: loopback config, service processes, plan
// requests and the independent checks of a returned trajectory.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "fivebar/contract/heartbeat.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/execution.h"
#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/model/robot_model.hpp"
#include "fivebar/topics.h"
#include "service_process.hpp"

namespace fivebar::test {

using kinematics::Joints;
using kinematics::Vec2;
using PlanClient = dds::Client<fivebar_PlanRequest, fivebar_PlanResponse>;

inline const std::string kBin = FIVEBAR_BIN_DIR;

/// One test's mesh: its own domain, a scratch directory, the services it started.
class Mesh {
 public:
  explicit Mesh(long domain) : domain_(domain) {
    ::setenv("CYCLONEDDS_URI", "file://" FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml", 1);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("fivebar_mesh_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    participant_ = std::make_unique<dds::Participant>(static_cast<dds_domainid_t>(domain));
  }
  ~Mesh() {
    participant_.reset();
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir_);
  }

  std::unique_ptr<ServiceProcess> start(const std::string& service, std::vector<std::string> args,
                                        const std::string& log_name) {
    args.insert(args.end(), {"--domain", std::to_string(domain_)});
    return std::make_unique<ServiceProcess>(kBin + "/" + service, std::move(args),
                                            dir_ / (log_name + ".log"));
  }
  /// envd, waited for until it serves; its state in the test's directory unless args name one.
  std::unique_ptr<ServiceProcess> envd(std::vector<std::string> args = {},
                                       const std::string& log = "envd") {
    give_envd_state_dir(args, dir_ / "envd-state");
    auto process = start("fivebar-envd", std::move(args), log);
    EXPECT_TRUE(process->wait_for_log("ready: instance")) << process->log_text();
    return process;
  }
  /// plannerd, waited for until it serves.
  std::unique_ptr<ServiceProcess> plannerd(std::vector<std::string> args = {},
                                           const std::string& log = "plannerd") {
    auto process = start("fivebar-plannerd", std::move(args), log);
    EXPECT_TRUE(process->wait_for_log("ready: instance")) << process->log_text();
    return process;
  }

  /// execd, waited for until its loop runs and it serves.
  std::unique_ptr<ServiceProcess> execd(std::vector<std::string> args = {},
                                        const std::string& log = "execd") {
    auto process = start("fivebar-execd", std::move(args), log);
    EXPECT_TRUE(process->wait_for_log("ready: instance")) << process->log_text();
    return process;
  }

  /// An obstacle file of the test's own (independent of deploy/ edits): a post at (0, 0.3) m, a
  /// bar and a wedge.
  std::string obstacle_file() const {
    const auto path = dir_ / "obstacles.yaml";
    std::ofstream(path)
        << "tool_radius: 0.010\nlinks_must_clear: false\nobstacles:\n"
           "  - name: post\n    circle: {centre: [0.0, 0.300], radius: 0.025}\n"
           "  - name: bar\n    box: {centre: [0.060, 0.400], size: [0.100, 0.020], angle_deg: 20}\n"
           "  - name: wedge\n    polygon: [[-0.110, 0.180], [-0.050, 0.180], [-0.080, 0.230]]\n";
    return path.string();
  }

  const dds::Participant& participant() const { return *participant_; }
  long domain() const { return domain_; }
  const std::filesystem::path& dir() const { return dir_; }
  std::string cli(const std::string& args) const {
    return std::string(FIVEBAR_CLI) + " " + args + " --domain " + std::to_string(domain_);
  }

 private:
  long domain_;
  std::filesystem::path dir_;
  std::unique_ptr<dds::Participant> participant_;
};

/// Stops a service (SIGSTOP): it keeps what it has taken and answers nothing, as one in the middle
/// of a long call does; kill() then ends it.
inline void freeze(const ServiceProcess& process) {
  ::kill(process.pid(), SIGSTOP);
}

/// Sees what the writers of its participant send on a command topic (a client's requests).
template <class T>
class SentSpy {
 public:
  SentSpy(const dds::Participant& participant, const char* topic)
      : topic_(participant, topic),
        reader_(participant, topic_, dds::reader_qos(dds::Profile::Command)) {}
  /// True once a sample was sent (waits up to 10 s).
  bool wait_for_one() {
    for (int i = 0; i < 100; ++i) {
      if (reader_.wait_for_data(DDS_MSECS(100)) && reader_.take(buffer_).count > 0) return true;
    }
    return false;
  }

 private:
  dds::Topic<T> topic_;
  dds::Reader<T> reader_;
  dds::SampleBuffer<T> buffer_{8};
};

inline dds::Endpoints plan_endpoints() {
  return {fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE, {}};
}

/// A request from joints to a Cartesian goal.
inline dds::Sample<fivebar_PlanRequest> plan_request(
    const Joints& start, const Vec2& goal, fivebar_PlanMethod method = fivebar_METHOD_AUTO) {
  dds::Sample<fivebar_PlanRequest> request;
  request->start_position[0] = start[0];
  request->start_position[1] = start[1];
  request->goal = {goal.x(), goal.y()};
  request->goal_mode = fivebar_WM_ANY;
  request->method = method;
  return request;
}

/// Joints of a tool position in a working mode (the test picks a mode that is free there).
inline Joints ik(const Vec2& tool, model::WorkingMode mode) {
  const kinematics::FiveBar five_bar(model::dextar());
  const auto q = five_bar.inverse(tool, mode);
  EXPECT_TRUE(q.has_value());
  return q.value_or(Joints::Zero());
}

/// Checks a trajectory on its own terms: times, start, rest at both ends, limits of the robot's
/// planning set, torques within the limit, and the goal reached by the direct kinematics.
inline void expect_valid_plan(const fivebar_PlanResponse& response, const Joints& start,
                              const Vec2& goal) {
  ASSERT_EQ(response.status, fivebar_PLAN_OK) << dds::view(response.message);
  const model::RobotModel robot = model::dextar();
  const kinematics::FiveBar five_bar(robot);
  const auto points = std::span(response.points._buffer, response.points._length);
  ASSERT_GE(points.size(), 2u);
  EXPECT_EQ(points.front().time_from_start, 0.0);
  EXPECT_NEAR(points.back().time_from_start, response.duration, 1e-12);
  const double acceleration =
      std::max(robot.planning.max_acceleration_dynamic, robot.planning.max_acceleration_kinematic);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) {
      ASSERT_GT(points[i].time_from_start, points[i - 1].time_from_start) << i;
    }
    for (int k = 0; k < 2; ++k) {
      ASSERT_LE(std::abs(points[i].velocity[k]), robot.planning.max_velocity * (1 + 1e-6)) << i;
      ASSERT_LE(std::abs(points[i].acceleration[k]), acceleration * (1 + 1e-6)) << i;
      ASSERT_LE(std::abs(points[i].effort[k]), robot.planning.max_torque * (1 + 1e-6)) << i;
    }
  }
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(points.front().position[k], start[k], 1e-9);
    EXPECT_NEAR(points.front().velocity[k], 0.0, 1e-6);
    EXPECT_NEAR(points.back().velocity[k], 0.0, 1e-6);
  }
  const auto reached = five_bar.direct({points.back().position[0], points.back().position[1]});
  ASSERT_TRUE(reached.has_value());
  EXPECT_LT((*reached - goal).norm(), 1e-6) << "goal (" << goal.x() << ", " << goal.y() << ")";
}

/// Takes the samples of topic `name` for up to `seconds`, each passed to `each` until it returns
/// true; true when one did.
template <class T, class Each>
inline bool take_for(const dds::Participant& participant, const char* name, const dds::Qos& qos,
                     double seconds, Each each) {
  dds::Topic<T> topic(participant, name);
  dds::Reader<T> reader(participant, topic, qos);
  dds::SampleBuffer<T> buffer(256);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (!reader.wait_for_data(DDS_MSECS(20))) continue;
    while (reader.take(buffer).count > 0) {
      for (std::size_t i = 0; i < buffer.size(); ++i) {
        if (buffer.valid(i) && each(buffer[i])) return true;
      }
    }
  }
  return false;
}

/// Waits (bounded) until execd's status satisfies pred.
template <class Pred>
inline bool wait_for_status(const dds::Participant& participant, Pred pred, double seconds = 10.0) {
  return take_for<fivebar_ExecutionStatus>(participant, fivebar_topic_names_EXECUTION_STATUS,
                                           dds::reader_qos(dds::Profile::State), seconds, pred);
}

}  // namespace fivebar::test
