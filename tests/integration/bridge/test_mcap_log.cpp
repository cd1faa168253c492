// fivebar-logd's MCAP run logs read by the MCAP project's own TypeScript reader: a node script
// (tests/bridge/check_mcap.mjs) opens them with McapIndexedReader (@mcap/core, zstd from
// @mcap/support) through their summary and decodes the joint states from the channel's omgidl
// schema. What it finds must agree with `fivebar log info` and with the joint states execd
// published during a motion, for a file closed by its logger and for one whose logger was killed
// (kill -9) and that `fivebar log repair` finished. Domain 81.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "../services/mesh_fixture.hpp"
#include "node_support.hpp"
#include "run_command.hpp"
#include "run_logs.hpp"

namespace fivebar::test {
namespace {

using nlohmann::json;

/// The CLI's offline log commands (they take no --domain).
std::string log_command(const std::string& args) {
  return std::string(FIVEBAR_CLI) + " log " + args;
}

/// The one run log in dir.
std::filesystem::path run_log_in(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (is_run_log(entry.path())) found.push_back(entry.path());
  }
  EXPECT_EQ(found.size(), 1u) << dir;
  return found.empty() ? std::filesystem::path() : found.front();
}

/// The file as McapIndexedReader sees it agrees with `fivebar log info`, and the joint states it
/// decodes equal those DDS delivered to the test, in an unbroken run of sequence numbers.
void expect_readers_agree(const std::filesystem::path& file,
                          const std::map<std::uint64_t, Stamped>& dds_samples) {
  SCOPED_TRACE(file.string());
  EXPECT_EQ(file.extension(), ".mcap");
  const CommandResult info_run = run_command(log_command("info --json " + file.string()), 60);
  ASSERT_EQ(info_run.exit_code, 0) << info_run.err;
  const json info = json::parse(info_run.out);
  EXPECT_EQ(info["format"], "mcap");
  const auto decoded_file = file.parent_path() / "decoded.jsonl";
  const CommandResult checked =
      run_command(kNode + " " + kJsDir + "/check_mcap.mjs --file " + file.string() +
                      " --topic fivebar/joint_state --out " + decoded_file.string(),
                  120);
  ASSERT_EQ(checked.exit_code, 0) << checked.err;
  const json mcap = json::parse(checked.out);

  const json& statistics = mcap["statistics"];
  EXPECT_EQ(statistics["messageCount"], std::to_string(info["messages"].get<std::uint64_t>()));
  EXPECT_EQ(statistics["messageStartTime"], std::to_string(info["first_ns"].get<std::int64_t>()));
  EXPECT_EQ(statistics["messageEndTime"], std::to_string(info["last_ns"].get<std::int64_t>()));
  EXPECT_EQ(statistics["channelCount"], info["topics"].size());
  EXPECT_EQ(mcap["chunkIndexes"], statistics["chunkCount"]);
  EXPECT_GT(mcap["chunkIndexes"].get<int>(), 10);  // one per 100 ms commit
  EXPECT_EQ(mcap["compression"], json::array({"zstd"}));
  EXPECT_EQ(mcap["outOfOrder"], 0);
  EXPECT_EQ(mcap["dataSectionCrcOk"], true);
  EXPECT_EQ(mcap["metadata"]["format"], "fivebar-log");
  EXPECT_EQ(mcap["metadata"]["run_id"], info["run_id"]);
  EXPECT_EQ(mcap["metadata"]["robots"], "dextar");
  std::map<std::string, json> channels;
  for (const json& channel : mcap["channels"]) channels[channel["topic"]] = channel;
  for (const json& topic : info["topics"]) {
    const std::string name = topic["name"];
    SCOPED_TRACE(name);
    ASSERT_TRUE(channels.contains(name));
    const json& channel = channels[name];
    EXPECT_EQ(channel["count"], std::to_string(topic["count"].get<std::uint64_t>()));
    EXPECT_EQ(channel["messageEncoding"], "cdr");
    EXPECT_EQ(channel["schemaName"], topic["type"]);
    EXPECT_EQ(channel["schemaEncoding"], "omgidl");
    EXPECT_EQ(mcap["read"].value(name, 0u), topic["count"].get<std::uint64_t>());
  }

  std::ifstream decoded(decoded_file);
  std::uint64_t count = 0;
  std::uint64_t compared = 0;
  std::uint64_t previous = 0;
  std::uint64_t gaps = 0;
  for (std::string line; std::getline(decoded, line); ++count) {
    const json message = json::parse(line);
    const std::uint64_t sequence = std::stoull(message["sequence_number"].get<std::string>());
    if (count > 0 && sequence != previous + 1) ++gaps;
    previous = sequence;
    const auto sample = dds_samples.find(sequence);
    if (sample == dds_samples.end()) continue;  // outside this test's reading window
    ++compared;
    const fivebar_JointState& state = sample->second.state;
    EXPECT_EQ(message["robot_id"], dds::view(state.robot_id));
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(message["position"][k].get<double>(), state.position[k]);
      EXPECT_EQ(message["velocity"][k].get<double>(), state.velocity[k]);
      EXPECT_EQ(message["effort"][k].get<double>(), state.effort[k]);
    }
  }
  for (const json& topic : info["topics"]) {
    if (topic["name"] == "fivebar/joint_state") {
      EXPECT_EQ(topic["count"], count);
    }
  }
  EXPECT_EQ(gaps, 0u);
  EXPECT_GT(compared, 1000u);
}

TEST(McapRunLog, TheMcapReaderAgreesWithLogInfoAndWhatExecdPublished) {
  skip_without_node();
  Mesh mesh(81);
  auto envd = mesh.envd();
  auto plannerd = mesh.plannerd();
  auto execd = mesh.execd();
  std::map<std::string, std::unique_ptr<ServiceProcess>> loggers;
  for (const std::string name : {"closed", "killed"}) {
    std::filesystem::create_directories(mesh.dir() / name);
    loggers[name] = mesh.start("fivebar-logd", {"--dir", (mesh.dir() / name).string()}, name);
    ASSERT_TRUE(loggers[name]->wait_for_log("ready: instance")) << loggers[name]->log_text();
  }
  std::map<std::uint64_t, Stamped> dds_samples;
  std::thread reader([&] { dds_samples = joint_states_for(mesh.participant(), 3.0); });
  const CommandResult motion = run_command(mesh.cli("execute --goal 50,300 --mm --json"), 60);
  reader.join();
  EXPECT_EQ(motion.exit_code, 0) << motion.out << motion.err;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // logd's batch (100 ms) commits
  loggers["killed"]->kill();
  EXPECT_EQ(loggers["closed"]->stop(), 0) << loggers["closed"]->log_text();

  expect_readers_agree(run_log_in(mesh.dir() / "closed"), dds_samples);
  const auto killed = run_log_in(mesh.dir() / "killed");
  const CommandResult repair = run_command(log_command("repair " + killed.string()), 60);
  EXPECT_EQ(repair.exit_code, 0) << repair.err;
  EXPECT_NE(repair.out.find("repaired"), std::string::npos) << repair.out;
  expect_readers_agree(killed, dds_samples);
}

}  // namespace
}  // namespace fivebar::test
