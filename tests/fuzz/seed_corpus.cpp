// Writes the generated part of the seed corpora (tests/fuzz/README.md): valid samples of the wire
// types in each encoding, a trajectory document and a small run log. Run from the source tree:
//   build/tests/bin/fuzz_seed_corpus tests/fuzz/corpus
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/execution/executor.hpp"
#include "fivebar/model/robot_model.hpp"
#include "fivebar/plan_json.hpp"
#include "fivebar/recorder/log_writer.hpp"

namespace {

namespace dds = fivebar::dds;
namespace fs = std::filesystem;
using fivebar::kinematics::Joints;

void write_file(const fs::path& path, std::span<const std::byte> bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

/// Big-endian XCDR1, what a writer on the other byte order sends.
template <class T>
std::vector<std::byte> big_endian(const T& sample) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, CDR_ENC_VERSION_1);
  dds_stream_write_with_byte_order(&os, reinterpret_cast<const char*>(&sample),
                                   dds::TypeSupport<T>::descriptor->m_ops, DDSRT_BOSEL_BE);
  std::vector<std::byte> bytes(4 + os.m_index);
  std::memcpy(bytes.data() + 4, os.m_buffer, os.m_index);
  dds_ostream_fini(&os);
  return bytes;
}

/// One sample in XCDR1, XCDR2 and big-endian XCDR1.
template <class T>
void write_encodings(const fs::path& dir, const std::string& name, const T& sample) {
  write_file(dir / (name + "_xcdr1"), dds::serialize(sample));
  write_file(dir / (name + "_xcdr2"), dds::serialize(sample, dds::Encoding::Xcdr2));
  write_file(dir / (name + "_big_endian"), big_endian(sample));
}

/// Three samples at rest at the robot's home, 1 ms apart: a trajectory execd accepts.
std::vector<fivebar::trajectory::TrajectoryPoint> rest_at_home() {
  const Joints home = fivebar::execution::default_home(fivebar::model::dextar());
  std::vector<fivebar::trajectory::TrajectoryPoint> points(3);
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].time = 1e-3 * static_cast<double>(i);
    points[i].position = home;
  }
  return points;
}

void fill(dds_sequence_fivebar_TrajectoryPoint& sequence,
          std::span<const fivebar::trajectory::TrajectoryPoint> points) {
  dds::resize(sequence, static_cast<std::uint32_t>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    fivebar_TrajectoryPoint& out = sequence._buffer[i];
    out.time_from_start = points[i].time;
    for (int j = 0; j < 2; ++j) {
      out.position[j] = points[i].position[j];
      out.velocity[j] = points[i].velocity[j];
      out.acceleration[j] = points[i].acceleration[j];
      out.effort[j] = points[i].effort[j];
    }
  }
}

void plan_requests(const fs::path& dir) {
  dds::Sample<fivebar_PlanRequest> goal;
  dds::assign_string(goal->client_id, "fuzz-client", "client_id");
  goal->request_id = 7;
  dds::assign_string(goal->robot_id, "dextar", "robot_id");
  goal->start_position[0] = 2.68513;
  goal->start_position[1] = 3.13156;
  goal->goal = {0.15, 0.225};
  goal->goal_mode = fivebar_WM_ANY;
  goal->method = fivebar_METHOD_STRAIGHT_LINE;
  write_encodings(dir, "goal", *goal);
  dds::Sample<fivebar_PlanRequest> path;
  dds::assign_string(path->client_id, "fuzz-client", "client_id");
  path->request_id = 8;
  path->start_from_current = true;
  path->method = fivebar_METHOD_CARTESIAN_PATH;
  path->limits = {{5.0, 4.0}, {50.0, 50.0}, {1000.0, 1000.0}, {10.0, 10.0}};
  dds::resize(path->cartesian_path, 3);
  path->cartesian_path._buffer[0] = {-0.155, -0.070};
  path->cartesian_path._buffer[1] = {-0.230, 0.005};
  path->cartesian_path._buffer[2] = {-0.305, -0.070};
  path->sample_period = 1e-3;
  path->timeout = 2.0;
  dds::assign_string(path->planner_id, "host-1", "planner_id");
  path->search = fivebar_SEARCH_QUICK;
  write_encodings(dir, "cartesian_path", *path);
}

void execution_commands(const fs::path& dir) {
  dds::Sample<fivebar_ExecutionCommand> execute;
  dds::assign_string(execute->client_id, "fuzz-client", "client_id");
  execute->command_id = 3;
  dds::assign_string(execute->robot_id, "dextar", "robot_id");
  execute->kind = fivebar_COMMAND_EXECUTE;
  execute->repeat = true;
  fill(execute->points, rest_at_home());
  write_encodings(dir, "execute", *execute);
  dds::Sample<fivebar_ExecutionCommand> stop;
  dds::assign_string(stop->client_id, "fuzz-client", "client_id");
  stop->kind = fivebar_COMMAND_STOP;
  write_file(dir / "stop_xcdr1", dds::serialize(*stop));
}

void plan_responses(const fs::path& dir) {
  dds::Sample<fivebar_PlanResponse> ok;
  dds::assign_string(ok->client_id, "fuzz-client", "client_id");
  ok->request_id = 7;
  dds::assign_string(ok->message, "", "message");
  dds::assign_string(ok->planner_id, "host-1", "planner_id");
  ok->method = fivebar_METHOD_STRAIGHT_LINE;
  ok->duration = 0.002;
  ok->planning_time = 0.01;
  ok->environment_version = 2;
  fill(ok->points, rest_at_home());
  write_encodings(dir, "ok", *ok);
  dds::Sample<fivebar_PlanResponse> refused;
  dds::assign_string(refused->client_id, "fuzz-client", "client_id");
  refused->status = fivebar_PLAN_INVALID_REQUEST;
  dds::assign_string(refused->message, "goal: not finite", "message");
  write_encodings(dir, "refused", *refused);
}

void trajectory_document(const fs::path& dir) {
  const auto points = rest_at_home();
  fivebar::cli::PlanSummary plan{"ok", "", "straight-line", "-+", "-+", 0.002, 0.01, points};
  const std::string text = fivebar::cli::plan_outcome_json(plan).dump(1);
  write_file(dir / "rest_at_home.json", std::as_bytes(std::span(text)));
}

/// A run log of two topics: joint states and one plan response.
void run_log(const fs::path& dir) {
  const fs::path path = dir / "two_topics.db3";
  fs::create_directories(dir);
  fs::remove(path);
  fivebar::recorder::LogWriter log(path, {{"run_id", "fuzz"}});
  log.add_topic(1, {"fivebar/joint_state", "fivebar::JointState", "cdr", ""});
  log.add_topic(2, {"fivebar/plan_response", "fivebar::PlanResponse", "cdr", ""});
  fivebar::recorder::Batch batch;
  dds::Sample<fivebar_JointState> state;
  dds::assign_string(state->robot_id, "dextar", "robot_id");
  for (std::uint64_t i = 0; i < 3; ++i) {
    state->sequence_number = i;
    state->stamp = 1e-3 * static_cast<double>(i);
    batch.add(1, 1'000'000 * static_cast<std::int64_t>(i + 1), dds::serialize(*state));
  }
  dds::Sample<fivebar_PlanResponse> response;
  dds::assign_string(response->client_id, "fuzz-client", "client_id");
  fill(response->points, rest_at_home());
  batch.add(2, 2'500'000, dds::serialize(*response));
  log.commit(batch, {{"lost_samples", "1"}, {"lost/fivebar/joint_state", "1"}});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seed_corpus CORPUS_DIR\n");
    return 2;
  }
  const fs::path corpus(argv[1]);
  plan_requests(corpus / "plan_request_cdr");
  execution_commands(corpus / "execution_command_cdr");
  plan_responses(corpus / "plan_response_serdata");
  trajectory_document(corpus / "trajectory_json");
  run_log(corpus / "run_log");
  return 0;
}
