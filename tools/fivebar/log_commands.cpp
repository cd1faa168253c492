// `fivebar log info|export|plot|start|stop|split` and `fivebar replay`: the run logs of
// fivebar-logd.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
#include "fivebar/contract/catalog.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/domain.hpp"
#include "fivebar/dds/request_reply.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/log_decode.hpp"
#include "fivebar/plot/figure.hpp"
#include "fivebar/recorder/log_reader.hpp"
#include "fivebar/recorder/replay.hpp"
#include "fivebar/run_plot.hpp"
#include "fivebar/topics.h"

namespace fivebar::cli {
namespace {

using recorder::LogReader;

/// The log, or UsageError saying why the file is not one.
std::unique_ptr<LogReader> open_log(const std::string& file) {
  try {
    return std::make_unique<LogReader>(file);
  } catch (const recorder::RecorderError& error) {
    throw UsageError(error.what());
  }
}

/// Runs a command body on a log, turning damage found while reading into a UsageError.
template <class Body>
void with_log(const std::string& file, Body body) {
  const auto log = open_log(file);
  try {
    body(*log);
  } catch (const recorder::RecorderError& error) {
    throw UsageError(error.what());
  }
}

dds::DomainConfig domain_config(std::optional<long> domain, const std::string& security) {
  try {
    return dds::DomainConfig::from_environment(domain, security);
  } catch (const dds::UsageError& error) {
    throw UsageError(error.what());
  }
}

std::uint64_t lost_on(const LogReader& log, const std::string& topic) {
  const std::string_view text =
      log.metadata_value(std::string(recorder::keys::kLostPrefix) + topic);
  std::uint64_t lost = 0;
  std::from_chars(text.data(), text.data() + text.size(), lost);
  return lost;
}

// ---------------------------------------------------------------- log info

struct InfoOptions {
  std::string file;
  bool json = false;
};

void run_info(const InfoOptions& options) {
  with_log(options.file, [&](const LogReader& log) {
    std::vector<std::string> robots;
    std::string robot_list{log.metadata_value(recorder::keys::kRobots)};
    for (std::size_t at = 0; !robot_list.empty() && at != std::string::npos;) {
      const std::size_t comma = robot_list.find(',', at);
      robots.push_back(
          robot_list.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
      at = comma == std::string::npos ? comma : comma + 1;
    }
    nlohmann::ordered_json services = nlohmann::ordered_json::array();
    for (const auto& [key, value] : log.metadata()) {
      if (key.starts_with(recorder::keys::kServicePrefix)) {
        services.push_back(
            {{"service", key.substr(recorder::keys::kServicePrefix.size())}, {"version", value}});
      }
    }
    nlohmann::ordered_json topics = nlohmann::ordered_json::array();
    for (const auto& topic : log.topics()) {
      topics.push_back({{"name", topic.info.name},
                        {"type", topic.info.type},
                        {"count", topic.count},
                        {"rate", topic.rate()},
                        {"bytes", topic.bytes},
                        {"lost", lost_on(log, topic.info.name)},
                        {"serialization_format", topic.info.serialization_format},
                        {"offered_qos", topic.info.offered_qos}});
    }
    if (options.json) {
      print_json(
          nlohmann::ordered_json{{"file", log.path().string()},
                                 {"format", recorder::format_name(log.format())},
                                 {"duration", log.duration()},
                                 {"start_time", static_cast<double>(log.first_ns()) * 1e-9},
                                 {"messages", log.message_count()},
                                 {"lost", log.lost_samples()},
                                 {"topics", topics},
                                 {"robots", robots},
                                 {"services", services},
                                 {"run_id", log.metadata_value(recorder::keys::kRunId)},
                                 {"file_index", log.metadata_value(recorder::keys::kFileIndex)},
                                 {"recorder", log.metadata_value(recorder::keys::kRecorder)},
                                 {"host", log.metadata_value(recorder::keys::kHost)},
                                 {"first_ns", log.first_ns()},
                                 {"last_ns", log.last_ns()}});
      return;
    }
    std::printf("file      %s (%s)\n", log.path().c_str(),
                std::string(recorder::format_name(log.format())).c_str());
    std::printf("run       %s, file %s, by %s on %s\n",
                std::string(log.metadata_value(recorder::keys::kRunId)).c_str(),
                std::string(log.metadata_value(recorder::keys::kFileIndex)).c_str(),
                std::string(log.metadata_value(recorder::keys::kRecorder)).c_str(),
                std::string(log.metadata_value(recorder::keys::kHost)).c_str());
    if (log.message_count() > 0)
      std::printf("start     %s\n",
                  (recorder::utc_text(log.first_ns(), "%Y-%m-%d %H:%M:%S") + " UTC").c_str());
    std::printf("duration  %.3f s\n", log.duration());
    std::printf("messages  %llu\n", static_cast<unsigned long long>(log.message_count()));
    std::printf("lost      %llu\n", static_cast<unsigned long long>(log.lost_samples()));
    std::printf("robots    %s\n", robot_list.empty() ? "-" : robot_list.c_str());
    for (const auto& service : services) {
      std::printf("service   %s %s\n", service["service"].get<std::string>().c_str(),
                  service["version"].get<std::string>().c_str());
    }
    std::printf("\n%-30s %-28s %9s %11s %6s\n", "topic", "type", "count", "rate [Hz]", "lost");
    for (const auto& topic : log.topics()) {
      std::printf("%-30s %-28s %9llu %11.1f %6llu\n", topic.info.name.c_str(),
                  topic.info.type.c_str(), static_cast<unsigned long long>(topic.count),
                  topic.rate(), static_cast<unsigned long long>(lost_on(log, topic.info.name)));
    }
  });
}

// ---------------------------------------------------------------- log export

struct ExportOptions {
  std::string file;
  std::string topic;
  bool csv = false;
  bool json = false;
  std::string out;
};

void run_export(const ExportOptions& options) {
  if (options.csv == options.json) throw UsageError("give one format: --csv or --json");
  with_log(options.file, [&](const LogReader& log) {
    const recorder::TopicRecord* topic = log.find_topic(options.topic);
    if (topic == nullptr) topic = log.find_topic("fivebar/" + options.topic);
    if (topic == nullptr) {
      std::string names;
      for (const auto& t : log.topics()) names += (names.empty() ? "" : ", ") + t.info.name;
      throw UsageError(options.file + " has no topic '" + options.topic + "' (it has " + names +
                       ")");
    }
    const Decoder* decode = find_decoder(topic->info.type);
    if (decode == nullptr) {
      std::string types;
      for (const auto& name : decodable_types()) types += (types.empty() ? "" : ", ") + name;
      throw UsageError("export cannot decode " + topic->info.type + " of " + topic->info.name +
                       "; it decodes " + types);
    }
    std::ofstream file;
    if (!options.out.empty()) {
      file.open(options.out);
      if (!file) throw UsageError("--out " + options.out + ": cannot be written");
    }
    std::ostream& out = options.out.empty() ? std::cout : file;
    CsvWriter csv(out);
    nlohmann::ordered_json samples = nlohmann::ordered_json::array();
    std::uint64_t undecodable = 0;
    std::uint64_t decodable = 0;
    const std::int64_t ids[] = {topic->id};
    auto cursor = log.messages(ids);
    recorder::MessageView message;
    while (cursor.next(message)) {
      auto decoded = (*decode)(message.data);
      if (!decoded) {
        ++undecodable;
        continue;
      }
      ++decodable;
      nlohmann::ordered_json row{
          {"time", static_cast<double>(message.timestamp_ns - log.first_ns()) * 1e-9},
          {"receive_time_ns", message.timestamp_ns}};
      row.update(*decoded);
      if (options.csv) {
        csv.row(row);
      } else {
        samples.push_back(std::move(row));
      }
    }
    const std::string skipped = "skipped " + std::to_string(undecodable) + " of " +
                                std::to_string(undecodable + decodable) + " messages of " +
                                topic->info.name + ": not valid " + topic->info.type;
    if (undecodable > 0 && decodable == 0) throw CommandFailed("log export: " + skipped);
    if (options.json) {
      out << nlohmann::ordered_json{{"topic", topic->info.name},
                                    {"type", topic->info.type},
                                    {"samples", samples}}
                 .dump()
          << "\n";
    }
    if (undecodable > 0) std::cerr << "fivebar log export: " << skipped << "\n";
  });
}

// ---------------------------------------------------------------- log plot

struct PlotOptions {
  std::string file;
  std::string png;
  std::string robot;
  bool degrees = false;
};

void run_plot(const PlotOptions& options) {
  with_log(options.file, [&](const LogReader& log) {
    const RunSeries run = read_run_series(log, options.robot);
    const std::string title = std::filesystem::path(options.file).filename().string() + ": robot " +
                              run.robot_id + ", " + std::to_string(run.time.size()) +
                              " joint states";
    try {
      draw_run_figure(run, title, options.degrees, options.png);
    } catch (const plot::PlotError& error) {
      throw UsageError(error.what());
    }
    std::printf("wrote %s (robot %s, %.3f s)\n", options.png.c_str(), run.robot_id.c_str(),
                run.time.back());
  });
}

// ---------------------------------------------------------------- log start|stop|split

struct ControlOptions {
  std::optional<long> domain;
  std::string security;  ///< --security DIR
  double wait = 5.0;
  std::string logger;
  std::string file;
  std::vector<std::string> topics;
  bool json = false;
};

void run_control(const ControlOptions& options, fivebar_LoggerAction action) {
  if (!(options.wait > 0.0 && options.wait < 3600.0))
    throw UsageError("--wait must be in (0, 3600) s");
  dds::Sample<fivebar_LoggerCommand> command;
  command->action = action;
  try {
    dds::assign_string(command->logger_id, options.logger, "--logger");
    dds::assign_string(command->file_name, options.file, "--file");
    if (options.topics.size() > 64) throw UsageError("--topics: at most 64");
    dds::resize(command->topic_names, static_cast<std::uint32_t>(options.topics.size()));
    for (std::size_t i = 0; i < options.topics.size(); ++i) {
      dds::assign_string(command->topic_names._buffer[i], options.topics[i], "--topics");
    }
  } catch (const dds::UsageError& error) {
    throw UsageError(error.what());
  }
  const dds::Participant participant(domain_config(options.domain, options.security));
  dds::Client<fivebar_LoggerCommand, fivebar_LoggerReply> client(
      participant, {fivebar_topic_names_LOGGER_COMMAND, fivebar_topic_names_LOGGER_REPLY, {}});
  dds::Sample<fivebar_LoggerReply> reply;
  const auto wait = static_cast<dds_duration_t>(options.wait * 1e9);
  const dds::CallResult result =
      client.call(*command, reply, {.attempt_timeout = wait, .attempts = 2, .match_timeout = wait});
  if (!result.ok()) throw CommandFailed("log: " + result.message);
  const std::string file{dds::view(reply->file_name)};
  const std::string reason{dds::view(reply->reason)};
  if (options.json) {
    print_json({{"accepted", reply->accepted},
                {"logger", dds::view(reply->logger_id)},
                {"file", file},
                {"reason", reason}});
  } else if (reply->accepted) {
    std::printf("accepted by %s: %s\n", std::string(dds::view(reply->logger_id)).c_str(),
                file.empty() ? "stopped" : ("recording to " + file).c_str());
  } else {
    std::printf("rejected by %s: %s\n", std::string(dds::view(reply->logger_id)).c_str(),
                reason.c_str());
  }
  if (!reply->accepted) throw CommandFailed("");
}

// ---------------------------------------------------------------- replay

struct ReplayOptions {
  std::string file;
  std::string rate = "1";
  bool loop = false;
  double start_offset = 0.0;
  std::vector<std::string> topics;
  std::string partition = "replay";
  std::optional<long> domain;
  std::string security;  ///< --security DIR
  double delay = 0.5;
  unsigned wait_readers = 0;
  double wait = 10.0;
  bool json = false;
};

std::atomic<bool> g_stop_replay{false};
void stop_replay(int) {
  g_stop_replay = true;
}

/// Throws UsageError unless `name` is a replay partition (idl/README.md, partitions): `replay` or
/// `replay-<name>` with letters, digits, '_', '.' and '-' after the dash, at most 64 characters.
/// No other name can reach the live traffic, which is in the default partition: the empty name is
/// that partition, and in Cyclone DDS a pattern of '*' matches it ('?' needs one character);
/// '[', ']' and the backslash are pattern characters for other vendors.
void check_replay_partition(const std::string& name) {
  const std::string rule =
      ": replay publishes only into 'replay' or 'replay-<name>' (letters, digits, '_', '.', '-'), "
      "never where live traffic is (the default partition)";
  if (name.empty()) {
    throw UsageError("--partition '': the empty name is the default partition" + rule);
  }
  const std::size_t pattern = name.find_first_of("*?[]\\");
  if (pattern != std::string::npos) {
    throw UsageError("--partition '" + name + "': '" + name[pattern] +
                     "' is a DDS wildcard, and a pattern can match the default partition" + rule);
  }
  constexpr std::string_view kReplay = "replay";
  const bool plain = name.size() <= 64 && name.starts_with(kReplay) &&
                     (name.size() == kReplay.size() ||
                      (name.size() > kReplay.size() + 1 && name[kReplay.size()] == '-' &&
                       std::all_of(name.begin() + kReplay.size(), name.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' ||
                                c == '.' || c == '-';
                       })));
  if (!plain) throw UsageError("--partition '" + name + "': not a replay partition" + rule);
}

double parse_rate(const std::string& text) {
  if (text == "max") return std::numeric_limits<double>::infinity();
  try {
    std::size_t used = 0;
    const double rate = std::stod(text, &used);
    if (used == text.size() && rate > 0.0 && std::isfinite(rate)) return rate;
  } catch (const std::exception&) {
  }
  throw UsageError("--rate must be a positive number or max, not '" + text + "'");
}

/// The recorded topics to replay: the chosen ones (or all), never a command topic.
std::vector<const recorder::TopicRecord*> replayed_topics(const LogReader& log,
                                                          const ReplayOptions& options,
                                                          std::vector<std::string>& skipped) {
  std::vector<const recorder::TopicRecord*> chosen;
  if (!options.topics.empty()) {
    for (const std::string& name : options.topics) {
      const recorder::TopicRecord* topic = log.find_topic(name);
      if (topic == nullptr) topic = log.find_topic("fivebar/" + name);
      if (topic == nullptr) throw UsageError(options.file + " has no topic '" + name + "'");
      const dds::TopicEntry* entry = contract::find_topic(topic->info.name);
      if (entry != nullptr && entry->command) {
        throw UsageError(topic->info.name + " is a command topic: replay never publishes commands");
      }
      chosen.push_back(topic);
    }
  } else {
    for (const auto& topic : log.topics()) chosen.push_back(&topic);
  }
  std::vector<const recorder::TopicRecord*> kept;
  for (const recorder::TopicRecord* topic : chosen) {
    const dds::TopicEntry* entry = contract::find_topic(topic->info.name);
    if (entry == nullptr || entry->type_name != topic->info.type) {
      skipped.push_back(topic->info.name + " (not a topic of this contract)");
    } else if (entry->command) {
      skipped.push_back(topic->info.name + " (command)");
    } else {
      kept.push_back(topic);
    }
  }
  return kept;
}

void run_replay(const ReplayOptions& options) {
  check_replay_partition(options.partition);
  recorder::ReplayOptions replay;
  replay.rate = parse_rate(options.rate);
  replay.loop = options.loop;
  replay.start_offset = finite_or_throw(options.start_offset, "--start-offset");
  if (replay.start_offset < 0.0) throw UsageError("--start-offset must be >= 0 s");
  if (!(options.delay >= 0.0 && options.delay < 3600.0))
    throw UsageError("--delay must be in [0, 3600) s");
  if (!(options.wait > 0.0 && options.wait < 3600.0))
    throw UsageError("--wait must be in (0, 3600) s");
  std::signal(SIGINT, stop_replay);
  std::signal(SIGTERM, stop_replay);
  with_log(options.file, [&](const LogReader& log) {
    std::vector<std::string> skipped;
    const auto topics = replayed_topics(log, options, skipped);
    for (const auto& note : skipped) std::cerr << "fivebar replay: not replaying " << note << "\n";
    const dds::Participant participant(domain_config(options.domain, options.security));
    const dds::Publisher publisher(participant, {options.partition});
    std::vector<std::unique_ptr<dds::UntypedTopic>> dds_topics;
    std::map<std::int64_t, std::unique_ptr<dds::SerializedWriter>> writers;
    nlohmann::json names = nlohmann::json::array();
    for (const recorder::TopicRecord* topic : topics) {
      const dds::TopicEntry& entry = *contract::find_topic(topic->info.name);
      dds_topics.push_back(std::make_unique<dds::UntypedTopic>(participant, entry));
      writers[topic->id] = std::make_unique<dds::SerializedWriter>(publisher, *dds_topics.back(),
                                                                   dds::writer_qos(entry.profile));
      replay.topic_ids.push_back(topic->id);
      names.push_back(topic->info.name);
    }
    if (writers.empty()) throw UsageError(options.file + ": nothing to replay");
    // Discovery: wait for the readers asked for, then the delay, so the first samples are seen.
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(options.wait);
    for (;;) {
      unsigned matched = 0;
      for (const auto& [id, writer] : writers) matched += writer->matched();
      if (matched >= options.wait_readers) break;
      if (std::chrono::steady_clock::now() > deadline) {
        throw CommandFailed("replay: " + std::to_string(matched) + " of " +
                            std::to_string(options.wait_readers) + " readers matched after " +
                            std::to_string(options.wait) + " s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(options.delay));
    const recorder::ReplayReport report = recorder::replay(
        log, replay,
        [&](const recorder::MessageView& message) {
          return writers.at(message.topic_id)->write(message.data) == dds::Retcode::Ok;
        },
        g_stop_replay);
    // Reliable readers get the last samples before the writers go.
    for (const auto& [id, writer] : writers) static_cast<void>(writer->wait_for_acks(DDS_SECS(2)));
    const nlohmann::json lateness{{"p50", report.lateness.quantile(0.5)},
                                  {"p99", report.lateness.quantile(0.99)},
                                  {"max", report.lateness.max()}};
    if (options.json) {
      print_json({{"published", report.published},
                  {"failed", report.failed},
                  {"passes", report.passes},
                  {"stopped", report.stopped},
                  {"wall_time", report.wall_time},
                  {"recorded_time", report.recorded_time},
                  {"speed", report.speed()},
                  {"lateness", lateness},
                  {"partition", options.partition},
                  {"topics", names}});
    } else {
      std::printf(
          "replayed %llu messages of %zu topics into partition '%s' in %.3f s (%.1fx real time)",
          static_cast<unsigned long long>(report.published), writers.size(),
          options.partition.c_str(), report.wall_time, report.speed());
      if (std::isfinite(replay.rate)) {
        std::printf(", lateness p50 %.1f us, p99 %.1f us, max %.1f us",
                    report.lateness.quantile(0.5) * 1e6, report.lateness.quantile(0.99) * 1e6,
                    report.lateness.max() * 1e6);
      }
      std::printf("\n");
    }
    if (report.failed > 0)
      throw CommandFailed("replay: " + std::to_string(report.failed) + " writes failed");
  });
}

}  // namespace

// ---------------------------------------------------------------- log repair

void run_repair(const std::string& file) {
  recorder::RepairReport report;
  try {
    report = recorder::repair_log(file);
  } catch (const recorder::RecorderError& error) {
    throw UsageError(error.what());
  }
  if (!report.repaired) {
    std::printf("%s: whole, left as it is (%llu messages)\n", file.c_str(),
                static_cast<unsigned long long>(report.messages));
    return;
  }
  std::printf(
      "%s: repaired: %llu messages in %llu chunks kept, %llu bytes of an unfinished record "
      "cut, summary written\n",
      file.c_str(), static_cast<unsigned long long>(report.messages),
      static_cast<unsigned long long>(report.chunks),
      static_cast<unsigned long long>(report.cut_bytes));
}

void register_log_commands(CLI::App& app) {
  CLI::App* log =
      app.add_subcommand("log", "inspect run logs of fivebar-logd, or control the running loggers");
  log->require_subcommand(1);

  auto info = std::make_shared<InfoOptions>();
  CLI::App* info_command =
      log->add_subcommand("info", "topics, counts, rates, duration and losses of a log file");
  info_command->add_option("FILE", info->file, "log file (MCAP or SQLite)")->required();
  info_command->add_flag("--json", info->json, "one JSON object on stdout");
  info_command->callback([info] { run_info(*info); });

  auto repaired = std::make_shared<std::string>();
  CLI::App* repair_command = log->add_subcommand(
      "repair",
      "write the summary (indexes, statistics) an MCAP log whose logger was killed lacks");
  repair_command->add_option("FILE", *repaired, "log file")->required();
  repair_command->callback([repaired] { run_repair(*repaired); });

  auto exported = std::make_shared<ExportOptions>();
  CLI::App* export_command =
      log->add_subcommand("export", "decode the messages of one topic as CSV or JSON");
  export_command->add_option("FILE", exported->file, "log file (MCAP or SQLite)")->required();
  export_command->add_option("--topic", exported->topic, "topic, e.g. fivebar/joint_state")
      ->required();
  export_command->add_flag("--csv", exported->csv, "one line per message, nested fields flattened");
  export_command->add_flag("--json", exported->json, "one JSON object with every message");
  export_command->add_option("--out", exported->out, "write here instead of stdout");
  export_command->callback([exported] { run_export(*exported); });

  auto plotted = std::make_shared<PlotOptions>();
  CLI::App* plot_command = log->add_subcommand(
      "plot", "position, velocity, torque and tracking error versus time per motor (PNG)");
  plot_command->add_option("FILE", plotted->file, "log file (MCAP or SQLite)")->required();
  plot_command->add_option("--png", plotted->png, "PNG to write")->required();
  plot_command->add_option("--robot", plotted->robot,
                           "robot id (default: the first one in the log)");
  plot_command->add_flag("--deg", plotted->degrees, "angles in degrees (SI otherwise)");
  plot_command->callback([plotted] { run_plot(*plotted); });

  const std::pair<const char*, fivebar_LoggerAction> actions[] = {{"start", fivebar_LOGGER_START},
                                                                  {"stop", fivebar_LOGGER_STOP},
                                                                  {"split", fivebar_LOGGER_SPLIT}};
  for (const auto& [name, action] : actions) {
    auto control = std::make_shared<ControlOptions>();
    CLI::App* command =
        log->add_subcommand(name, std::string(name) + " the recording of the running loggers");
    command->add_option("--domain", control->domain, "DDS domain id (default 0)");
    command->add_option("--security", control->security, dds::kSecurityOptionHelp);
    command->add_option("--wait", control->wait, "how long to wait for a logger [s]")
        ->capture_default_str();
    command->add_option("--logger", control->logger,
                        "instance id of the logger (default: every logger)");
    if (action != fivebar_LOGGER_STOP)
      command->add_option("--file", control->file, "name of the new file in its directory");
    if (action == fivebar_LOGGER_START)
      command->add_option("--topics", control->topics, "topics to record (default: all)");
    command->add_flag("--json", control->json, "one JSON object on stdout");
    command->callback([control, action = action] { run_control(*control, action); });
  }

  auto replay = std::make_shared<ReplayOptions>();
  CLI::App* replay_command = app.add_subcommand("replay",
                                                "republish a log with its recorded timing, into "
                                                "the 'replay' partition; never its command topics");
  replay_command->add_option("FILE", replay->file, "log file (MCAP or SQLite)")->required();
  replay_command
      ->add_option("--rate", replay->rate, "speed: 1 is real time, max as fast as possible")
      ->capture_default_str();
  replay_command->add_flag("--loop", replay->loop, "start again at the end until interrupted");
  replay_command->add_option("--start-offset", replay->start_offset,
                             "skip this much of the log's start [s]");
  replay_command->add_option("--topics", replay->topics,
                             "topics to replay (default: every non-command topic)");
  replay_command
      ->add_option("--partition", replay->partition,
                   "DDS partition to publish in: replay or replay-<name>, never a wildcard")
      ->capture_default_str();
  replay_command->add_option("--domain", replay->domain, "DDS domain id (default 0)");
  replay_command->add_option("--security", replay->security, dds::kSecurityOptionHelp);
  replay_command
      ->add_option("--delay", replay->delay,
                   "wait this long for discovery before the first message [s]")
      ->capture_default_str();
  replay_command->add_option(
      "--wait-readers", replay->wait_readers,
      "first wait until this many readers are matched, summed over the topics");
  replay_command->add_option("--wait", replay->wait, "longest wait for those readers [s]")
      ->capture_default_str();
  replay_command->add_flag("--json", replay->json, "a JSON summary on stdout");
  replay_command->callback([replay] { run_replay(*replay); });
}

}  // namespace fivebar::cli
