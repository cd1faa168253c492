// `fivebar replay` and `fivebar log info|export|plot` as processes, on log files the test writes
// itself (real CDR of the contract's types). Domains 217-219.
#include <gtest/gtest.h>

#include <signal.h>

#include <fstream>
#include <map>
#include <sstream>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/recorder/log_writer.hpp"
#include "logger_fixture.hpp"
#include "png_image.hpp"

namespace fivebar::test {
namespace {

using recorder::LogReader;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint64_t kJointStates = 500;

/// A log (SQLite unless told) of 500 joint states at 1 kHz and 5 execution statuses, plus one
/// sample of each command topic and a plan response: everything a recorded run holds.
std::filesystem::path write_run(const std::filesystem::path& dir,
                                recorder::LogFormat format = recorder::LogFormat::Sqlite) {
  const auto file = dir / ("run" + std::string(recorder::file_extension(format)));
  recorder::LogWriter writer(file, {{std::string(recorder::keys::kRobots), "sim"}}, format);
  std::map<std::string_view, std::int64_t> ids;
  for (const char* name :
       {fivebar_topic_names_JOINT_STATE, fivebar_topic_names_EXECUTION_STATUS,
        fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_PLAN_RESPONSE,
        fivebar_topic_names_EXECUTION_COMMAND, fivebar_topic_names_OBSTACLE_COMMAND,
        fivebar_topic_names_LOGGER_COMMAND}) {
    const dds::TopicEntry& entry = *contract::find_topic(name);
    ids[entry.name] = static_cast<std::int64_t>(ids.size()) + 1;
    writer.add_topic(ids[entry.name],
                     {std::string(entry.name), std::string(entry.type_name), "cdr", ""});
  }
  recorder::Batch batch;
  const std::int64_t t0 = recorder::wall_clock_ns();
  const auto at = [&](std::uint64_t i) { return t0 + static_cast<std::int64_t>(i) * kMs; };
  const auto add = [&](const char* topic, std::uint64_t i, const std::vector<std::byte>& bytes) {
    batch.add(ids.at(topic), at(i), bytes);
  };
  fivebar_PlanRequest plan{};
  std::snprintf(plan.client_id, sizeof plan.client_id, "operator");
  plan.request_id = 7;
  plan.goal = {0.15, 0.225};
  plan.method = fivebar_METHOD_STRAIGHT_LINE;
  add(fivebar_topic_names_PLAN_REQUEST, 0, dds::serialize(plan));
  add(fivebar_topic_names_PLAN_RESPONSE, 0, dds::serialize(fivebar_PlanResponse{}));
  fivebar_ExecutionCommand command{};
  command.command_id = 8;
  command.kind = fivebar_COMMAND_STOP;
  add(fivebar_topic_names_EXECUTION_COMMAND, 1, dds::serialize(command));
  fivebar_Obstacle disc{};
  std::snprintf(disc.name, sizeof disc.name, "post");
  disc.shape = fivebar_SHAPE_CIRCLE;
  disc.center = {0.0, 0.3};
  disc.radius = 0.02;
  fivebar_ObstacleCommand obstacles{};
  obstacles.obstacles = {1, 1, &disc, false};
  add(fivebar_topic_names_OBSTACLE_COMMAND, 1, dds::serialize(obstacles));
  add(fivebar_topic_names_LOGGER_COMMAND, 1, dds::serialize(fivebar_LoggerCommand{}));
  fivebar_JointState state{};
  std::snprintf(state.robot_id, sizeof state.robot_id, "sim");
  for (std::uint64_t i = 0; i < kJointStates; ++i) {
    state.sequence_number = i + 1;
    state.stamp = 100.0 + static_cast<double>(i) * 1e-3;
    state.position[0] = 0.001 * static_cast<double>(i);
    state.desired_position[0] = state.position[0] + 1e-4;
    state.position_error[0] = 1e-4;
    state.effort[1] = -2.0;
    add(fivebar_topic_names_JOINT_STATE, i, dds::serialize(state));
    if (i % 100 == 0) {
      fivebar_ExecutionStatus status{};
      std::snprintf(status.robot_id, sizeof status.robot_id, "sim");
      status.progress = static_cast<double>(i) / kJointStates;
      add(fivebar_topic_names_EXECUTION_STATUS, i, dds::serialize(status));
    }
  }
  writer.commit(batch, {{std::string(recorder::keys::kLostSamples), "0"}});
  writer.close();
  return file;
}

/// One sample per topic: its name, type name and serialized bytes.
struct OneSample {
  std::string topic;
  std::string type;
  std::vector<std::byte> bytes;
};

/// A sample of a topic of the contract (its type name from the catalog).
OneSample catalogued(const char* topic, std::vector<std::byte> bytes) {
  const dds::TopicEntry& entry = *contract::find_topic(topic);
  return {std::string(entry.name), std::string(entry.type_name), std::move(bytes)};
}

/// A log holding one sample of each topic given.
void write_samples(const std::filesystem::path& file, const std::vector<OneSample>& samples) {
  recorder::LogWriter writer(file, {});
  recorder::Batch batch;
  std::int64_t id = 0;
  for (const OneSample& sample : samples) {
    writer.add_topic(++id, {sample.topic, sample.type, "cdr", ""});
    batch.add(id, recorder::wall_clock_ns(), sample.bytes);
  }
  writer.commit(batch, {});
  writer.close();
}

/// Serialized readers of every topic of the contract in one partition, keeping all they get.
class EveryTopic {
 public:
  EveryTopic(const dds::Participant& participant, const std::vector<std::string>& partitions)
      : subscriber_(participant, partitions) {
    for (const dds::TopicEntry& entry : contract::topic_catalog()) {
      topics_.push_back(std::make_unique<dds::UntypedTopic>(participant, entry));
      readers_.push_back(std::make_unique<dds::SerializedReader>(
          subscriber_, *topics_.back(), dds::reader_qos(entry.profile).keep_all()));
    }
  }
  /// Takes what arrived; the bytes per topic, in arrival order.
  std::map<std::string, std::vector<std::vector<std::byte>>>& take() {
    for (auto& reader : readers_) {
      auto keep = [&](dds::SerializedView bytes, const dds_sample_info_t&) {
        received_[reader->topic_name()].emplace_back(bytes.begin(), bytes.end());
      };
      while (reader->take(keep).count > 0) {
      }
    }
    return received_;
  }

 private:
  dds::Subscriber subscriber_;
  std::vector<std::unique_ptr<dds::UntypedTopic>> topics_;
  std::vector<std::unique_ptr<dds::SerializedReader>> readers_;
  std::map<std::string, std::vector<std::vector<std::byte>>> received_;
};

TEST(ReplayCli, RepublishesIntoTheReplayPartitionAndNeverTheCommands) {
  LoggerMesh mesh(217);
  const auto file = write_run(mesh.dir());
  EveryTopic replayed(mesh.participant(), {"replay"});
  EveryTopic live(mesh.participant(), {});
  // Three topics are replayed (joint_state, execution_status, plan_response): wait for our readers,
  // then for them to know the replay's writers (a writer matches a reader before the reader matches
  // it, and the reader drops what comes first: the first joint state was lost under load).
  const auto run =
      run_command(mesh.cli("replay " + file.string() +
                           " --rate max --json --delay 0.3 --wait-readers 3" + mesh.domain_arg()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto summary = nlohmann::json::parse(run.out);
  EXPECT_EQ(summary["published"], kJointStates + 5 + 1);
  EXPECT_EQ(summary["partition"], "replay");
  EXPECT_EQ(summary["topics"].size(), 3u);
  for (const char* command :
       {"execution_command", "plan_request", "obstacle_command", "logger_command"}) {
    EXPECT_NE(run.err.find(std::string("fivebar/") + command + " (command)"), std::string::npos)
        << run.err;
  }

  std::this_thread::sleep_for(
      std::chrono::milliseconds(300));  // anything stray would be here by now
  auto& got = replayed.take();
  const LogReader log(file);
  for (const char* topic : {fivebar_topic_names_JOINT_STATE, fivebar_topic_names_EXECUTION_STATUS,
                            fivebar_topic_names_PLAN_RESPONSE}) {
    SCOPED_TRACE(topic);
    const std::int64_t ids[] = {log.find_topic(topic)->id};
    auto cursor = log.messages(ids);
    recorder::MessageView message;
    std::size_t i = 0;
    while (cursor.next(message)) {
      ASSERT_LT(i, got[topic].size());
      EXPECT_TRUE(std::equal(message.data.begin(), message.data.end(), got[topic][i].begin(),
                             got[topic][i].end()));
      ++i;
    }
    EXPECT_EQ(got[topic].size(), i);
  }
  for (const char* command :
       {fivebar_topic_names_PLAN_REQUEST, fivebar_topic_names_EXECUTION_COMMAND,
        fivebar_topic_names_OBSTACLE_COMMAND, fivebar_topic_names_LOGGER_COMMAND}) {
    EXPECT_EQ(got[command].size(), 0u) << command;
  }
  for (const auto& [topic, samples] : live.take())
    EXPECT_EQ(samples.size(), 0u) << topic << " in the live partition";
}

TEST(ReplayCli, RefusesCommandTopicsAndBadOptions) {
  LoggerMesh mesh(218);
  const auto file = write_run(mesh.dir()).string();
  const auto replay = [&](const std::string& args) {
    return run_command(mesh.cli("replay " + file + " --delay 0 " + args + mesh.domain_arg()));
  };
  for (const char* command : {"fivebar/execution_command", "plan_request",
                              "fivebar/obstacle_command", "fivebar/logger_command"}) {
    const auto refused = replay(std::string("--topics joint_state ") + command);
    EXPECT_EQ(refused.exit_code, 2) << command;
    EXPECT_NE(refused.err.find("is a command topic: replay never publishes commands"),
              std::string::npos)
        << refused.err;
  }
  EXPECT_EQ(replay("--topics fivebar/no_such").exit_code, 2);
  EXPECT_EQ(replay("--rate 0").exit_code, 2);
  EXPECT_EQ(replay("--rate fast").exit_code, 2);
  EXPECT_EQ(replay("--start-offset -1").exit_code, 2);
  EXPECT_EQ(replay("--partition ''").exit_code, 2);
}

TEST(ReplayCli, KeepsTheRecordedTimingAndLoopsUntilInterrupted) {
  LoggerMesh mesh(219);
  const auto file = write_run(mesh.dir(), recorder::LogFormat::Mcap).string();
  // At 1x the replay cannot finish before the recording's 0.499 s have passed (a lower bound,
  // not a timing target; `fivebar bench logger` measures the lateness).
  const auto once =
      run_command(mesh.cli("replay " + file + " --json --delay 0" + mesh.domain_arg()));
  ASSERT_EQ(once.exit_code, 0) << once.err;
  const auto summary = nlohmann::json::parse(once.out);
  EXPECT_GE(summary["wall_time"].get<double>(), 0.499);
  EXPECT_NEAR(summary["recorded_time"].get<double>(), 0.499, 1e-9);
  EXPECT_GE(summary["lateness"]["p99"].get<double>(), 0.0);
  EXPECT_EQ(summary["passes"], 1);

  EveryTopic replayed(mesh.participant(), {"replay"});
  ServiceProcess looping(FIVEBAR_CLI,
                         {"replay", file, "--loop", "--rate", "4", "--json", "--delay", "0",
                          "--domain", std::to_string(mesh.domain())},
                         mesh.dir() / "loop.log");
  // Interrupt it once three passes have started arriving.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (replayed.take()[fivebar_topic_names_JOINT_STATE].size() < 2 * kJointStates + 10 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(looping.pid(), SIGINT);
  ASSERT_TRUE(looping.wait_for_log("\"stopped\":true", std::chrono::seconds(10)))
      << looping.log_text();
  EXPECT_EQ(looping.stop(), 0);
  const auto looped = last_json_line(looping.log_text());
  EXPECT_GE(looped["passes"].get<int>(), 2);
  EXPECT_GE(looped["published"].get<std::uint64_t>(),
            looped["passes"].get<std::uint64_t>() * (kJointStates + 6));
}

TEST(LogCli, InfoExportAndPlotARun) {
  LoggerMesh mesh(219);
  const auto file = write_run(mesh.dir(), recorder::LogFormat::Mcap).string();
  const auto info = run_command(mesh.cli("log info --json " + file));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto json = nlohmann::json::parse(info.out);
  EXPECT_NEAR(json["duration"].get<double>(), 0.499, 1e-9);
  EXPECT_EQ(json["lost"], 0);
  ASSERT_EQ(json["topics"].size(), 7u);
  EXPECT_EQ(json["topics"][0]["name"], fivebar_topic_names_JOINT_STATE);
  EXPECT_EQ(json["topics"][0]["type"], "fivebar::JointState");
  EXPECT_EQ(json["topics"][0]["count"], kJointStates);
  EXPECT_NEAR(json["topics"][0]["rate"].get<double>(), 1000.0, 1e-6);
  EXPECT_EQ(json["robots"], nlohmann::json::array({"sim"}));
  const auto text = run_command(mesh.cli("log info " + file));
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("fivebar/joint_state"), std::string::npos);

  const auto csv = run_command(mesh.cli("log export " + file + " --topic joint_state --csv"));
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  std::istringstream lines(csv.out);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(
      header.rfind("time,receive_time_ns,robot_id,sequence_number,stamp,position_0,position_1,", 0),
      0u)
      << header;
  std::string line;
  std::size_t rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    std::vector<std::string> fields;
    std::istringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    ASSERT_GE(fields.size(), 6u) << line;
    EXPECT_EQ(fields[2], "sim");
    EXPECT_EQ(fields[3], std::to_string(rows));
    EXPECT_DOUBLE_EQ(std::stod(fields[5]), 0.001 * static_cast<double>(rows - 1));
  }
  EXPECT_EQ(rows, kJointStates);

  const auto exported =
      run_command(mesh.cli("log export " + file + " --topic fivebar/execution_status --json"));
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const auto statuses = nlohmann::json::parse(exported.out);
  ASSERT_EQ(statuses["samples"].size(), 5u);
  EXPECT_EQ(statuses["samples"][2]["progress"], 0.4);
  EXPECT_EQ(statuses["samples"][2]["state"], "IDLE");
  EXPECT_EQ(statuses["samples"][2]["timing"]["cycles"], 0);
  // Every type of the contract decodes: commands as they were sent, point arrays as their count.
  const auto samples_of = [&](const std::string& log, const std::string& topic) {
    const auto result =
        run_command(mesh.cli("log export " + log + " --topic " + topic + " --json"));
    EXPECT_EQ(result.exit_code, 0) << topic << ": " << result.err;
    return nlohmann::json::parse(result.out)["samples"];
  };
  const auto requests = samples_of(file, "fivebar/plan_request");
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0]["client_id"], "operator");
  EXPECT_EQ(requests[0]["request_id"], 7);
  EXPECT_EQ(requests[0]["goal"], nlohmann::json::array({0.15, 0.225}));
  EXPECT_EQ(requests[0]["method"], "straight");
  const auto commands = samples_of(file, "fivebar/execution_command");
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0]["command_id"], 8);
  EXPECT_EQ(commands[0]["kind"], "stop");
  EXPECT_EQ(commands[0]["point_count"], 0);
  const auto obstacle_csv =
      run_command(mesh.cli("log export " + file + " --topic fivebar/obstacle_command --csv"));
  ASSERT_EQ(obstacle_csv.exit_code, 0) << obstacle_csv.err;
  EXPECT_NE(obstacle_csv.out.find("obstacles_0.name"), std::string::npos) << obstacle_csv.out;
  EXPECT_NE(obstacle_csv.out.find("post,circle,0"), std::string::npos) << obstacle_csv.out;
  for (const char* topic : {"fivebar/plan_response", "fivebar/logger_command"}) {
    EXPECT_EQ(
        run_command(mesh.cli("log export " + file + " --topic " + topic + " --json")).exit_code, 0)
        << topic;
  }
  // The durable environment topics: a robot and its map, the map's arrays as their counts.
  const auto environment = (mesh.dir() / "environment.db3").string();
  {
    fivebar_RobotDescription robot{};
    std::snprintf(robot.robot_id, sizeof robot.robot_id, "dextar");
    robot.proximal_length[0] = 0.2;
    fivebar_WorkingMode modes[] = {fivebar_WM_MINUS_PLUS};
    robot.working_modes = {1, 1, modes, false};
    fivebar_JointSpaceMap map{};
    std::snprintf(map.robot_id, sizeof map.robot_id, "dextar");
    std::uint32_t pairs[] = {0, 1, 1, 2};
    map.adjacency = {4, 4, pairs, false};
    write_samples(environment,
                  {catalogued(fivebar_topic_names_ROBOT_DESCRIPTION, dds::serialize(robot)),
                   catalogued(fivebar_topic_names_JOINT_SPACE_MAP, dds::serialize(map))});
  }
  const auto robots = samples_of(environment, "robot_description");
  ASSERT_EQ(robots.size(), 1u);
  EXPECT_EQ(robots[0]["proximal_length"][0], 0.2);
  EXPECT_EQ(robots[0]["working_modes"], nlohmann::json::array({"-+"}));
  const auto maps = samples_of(environment, "joint_space_map");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps[0]["adjacency_count"], 2);
  EXPECT_EQ(maps[0]["box_count"], 0);

  // A type this build does not know (another contract version, another vendor's topic) is refused.
  const auto other = mesh.dir() / "other_type.db3";
  write_samples(other,
                {{"vendor/thing", "vendor::Thing", std::vector<std::byte>(16, std::byte{1})}});
  const auto undecodable =
      run_command(mesh.cli("log export " + other.string() + " --topic vendor/thing --json"));
  EXPECT_EQ(undecodable.exit_code, 2);
  EXPECT_NE(undecodable.err.find("cannot decode vendor::Thing"), std::string::npos)
      << undecodable.err;
  EXPECT_EQ(run_command(mesh.cli("log export " + file + " --topic joint_state")).exit_code,
            2);  // no format

  const auto png = mesh.dir() / "run.png";
  const auto plotted =
      run_command(mesh.cli("log plot " + file + " --png " + png.string() + " --deg"));
  ASSERT_EQ(plotted.exit_code, 0) << plotted.err;
  const PngImage image(png);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image.width(), 1600);
  EXPECT_EQ(image.height(), 1800);
  std::size_t coloured = 0;
  for (int y = 0; y < image.height(); y += 3) {
    for (int x = 0; x < image.width(); x += 3) {
      const std::uint32_t p = image.pixel(x, y);
      const int r = (p >> 16) & 0xff, g = (p >> 8) & 0xff, b = p & 0xff;
      coloured += std::max({r, g, b}) - std::min({r, g, b}) > 60;
    }
  }
  EXPECT_GT(coloured, 500u);  // the eight panels' curves
}

TEST(LogCli, EveryVerbRefusesBadFilesClearly) {
  LoggerMesh mesh(219);
  const auto good = write_run(mesh.dir());
  const auto dir = mesh.dir();
  std::ofstream(dir / "text.db3") << std::string(300, 'x');
  std::ofstream(dir / "empty.db3").close();
  std::filesystem::copy_file(good, dir / "cut.db3");
  std::filesystem::resize_file(dir / "cut.db3", std::filesystem::file_size(good) / 2 + 10);
  ASSERT_EQ(
      run_command("sqlite3 '" + (dir / "other.db3").string() + "' 'CREATE TABLE t (x)'").exit_code,
      0);
  const std::vector<std::pair<std::string, std::string>> bad{{"missing.db3", "no such file"},
                                                             {"empty.db3", "empty file"},
                                                             {"text.db3", "not an SQLite database"},
                                                             {"cut.db3", "truncated"},
                                                             {"other.db3", "not a fivebar log"}};
  const std::vector<std::pair<std::string, std::string>> verbs{
      {"log info", ""},
      {"log info", "--json"},
      {"log export", "--topic joint_state --csv"},
      {"log plot", "--png " + (dir / "x.png").string()},
      {"replay", "--delay 0" + mesh.domain_arg()}};
  for (const auto& [name, words] : bad) {
    const std::string path = (dir / name).string();
    for (const auto& [verb, options] : verbs) {
      const std::string command = verb + " " + path + " " + options;
      const auto result = run_command(mesh.cli(command));
      EXPECT_EQ(result.exit_code, 2) << command;
      EXPECT_NE(result.err.find(path), std::string::npos) << command << ": " << result.err;
      EXPECT_NE(result.err.find(words), std::string::npos) << command << ": " << result.err;
      EXPECT_TRUE(result.out.empty()) << command << ": " << result.out;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

}  // namespace
}  // namespace fivebar::test
