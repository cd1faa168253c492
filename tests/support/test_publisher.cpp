// fivebar-test-publisher: stands in for fivebar-execd in the logger tests. Publishes
// fivebar/joint_state at a fixed rate (absolute-time pacing on CLOCK_MONOTONIC) and
// fivebar/execution_status at a lower one, with the executor's QoS, and prints what it published
// as one JSON line. Waits for a reader of the joint states (and a moment for discovery to finish)
// before starting, and for their acknowledgements before leaving.
#include <CLI/CLI.hpp>

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/topic.hpp"
#include "fivebar/topics.h"

namespace dds = fivebar::dds;

namespace {

void sleep_until(const timespec& at) {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) != 0) {
  }
}

void advance(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1'000'000'000) {
    t.tv_nsec -= 1'000'000'000;
    ++t.tv_sec;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fivebar-test-publisher: joint states and execution status at fixed rates, for tests"};
  long domain = 0;
  std::string robot = "sim";
  double rate = 1000.0;
  double duration = 1.0;
  double status_rate = 10.0;
  unsigned skip_every = 0;
  unsigned readers = 1;
  app.add_option("--domain", domain)->required();
  app.add_option("--robot", robot);
  app.add_option("--rate", rate, "joint states per second");
  app.add_option("--duration", duration, "[s]");
  app.add_option("--status-rate", status_rate, "execution status per second (0: none)");
  app.add_option("--skip-every", skip_every,
                 "leave out every n-th sequence number (a simulated loss)");
  app.add_option("--readers", readers, "joint-state readers to wait for");
  double settle = 0.5;
  app.add_option("--settle", settle, "wait after the readers matched [s]");
  CLI11_PARSE(app, argc, argv);

  dds::Participant participant(static_cast<dds_domainid_t>(domain));
  dds::Topic<fivebar_JointState> joint_topic(participant, fivebar_topic_names_JOINT_STATE);
  dds::Topic<fivebar_ExecutionStatus> status_topic(participant,
                                                   fivebar_topic_names_EXECUTION_STATUS);
  dds::Writer<fivebar_JointState> joints(participant, joint_topic,
                                         dds::writer_qos(dds::Profile::State));
  dds::Writer<fivebar_ExecutionStatus> statuses(participant, status_topic,
                                                dds::writer_qos(dds::Profile::State));
  const bool with_status = status_rate > 0.0;
  if (!joints.wait_for_readers(readers, DDS_SECS(20)) ||
      (with_status && !statuses.wait_for_readers(readers, DDS_SECS(20)))) {
    std::fprintf(stderr, "fivebar-test-publisher: no reader after 20 s\n");
    return 1;
  }
  // The writer has seen the readers; give the readers the moment it takes them to see the writer
  // (a volatile reader does not get what was written before its side of the match).
  std::this_thread::sleep_for(std::chrono::duration<double>(settle));
  fivebar_JointState state{};
  fivebar_ExecutionStatus status{};
  dds::assign_string(state.robot_id, robot, "--robot");
  dds::assign_string(status.robot_id, robot, "--robot");
  const auto cycles = static_cast<std::uint64_t>(std::llround(duration * rate));
  const auto period = static_cast<long>(1e9 / rate);
  const auto status_every =
      with_status ? static_cast<std::uint64_t>(std::max(1.0, std::round(rate / status_rate)))
                  : cycles + 1;
  std::uint64_t joint_count = 0;
  std::uint64_t status_count = 0;
  std::uint64_t failed = 0;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (std::uint64_t cycle = 1; cycle <= cycles; ++cycle) {
    advance(next, period);
    sleep_until(next);
    const double t = static_cast<double>(cycle) / rate;
    state.sequence_number = cycle;
    state.stamp = static_cast<double>(next.tv_sec) + static_cast<double>(next.tv_nsec) * 1e-9;
    for (int k = 0; k < 2; ++k) {
      state.desired_position[k] = std::sin(2.0 * t + k);
      state.desired_velocity[k] = 2.0 * std::cos(2.0 * t + k);
      state.position[k] = state.desired_position[k] - 1e-3 * std::sin(7.0 * t);
      state.velocity[k] = state.desired_velocity[k];
      state.position_error[k] = state.desired_position[k] - state.position[k];
      state.effort[k] = 0.5 * std::sin(3.0 * t + k);
    }
    state.state = fivebar_STATE_EXECUTING;
    state.working_mode = fivebar_WM_MINUS_PLUS;
    if (skip_every == 0 || cycle % skip_every != 0) {
      if (joints.write(state) == dds::Retcode::Ok) {
        ++joint_count;
      } else {
        ++failed;
      }
    }
    if (cycle % status_every == 0) {
      status.state = fivebar_STATE_EXECUTING;
      status.progress = static_cast<double>(cycle) / static_cast<double>(cycles);
      status.timing.cycles = cycle;
      if (statuses.write(status) == dds::Retcode::Ok) {
        ++status_count;
      } else {
        ++failed;
      }
    }
  }
  const bool acked = dds_wait_for_acks(joints.handle(), DDS_SECS(10)) == DDS_RETCODE_OK &&
                     dds_wait_for_acks(statuses.handle(), DDS_SECS(10)) == DDS_RETCODE_OK;
  std::printf(
      "{\"joint_state\":%llu,\"execution_status\":%llu,\"failed\":%llu,\"last_sequence\":%llu,"
      "\"acked\":%s}\n",
      static_cast<unsigned long long>(joint_count), static_cast<unsigned long long>(status_count),
      static_cast<unsigned long long>(failed), static_cast<unsigned long long>(cycles),
      acked ? "true" : "false");
  return failed == 0 && acked ? 0 : 1;
}
