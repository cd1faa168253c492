// `fivebar log export` on run logs whose messages do not all decode (issue 18): the log files are
// written here with the recorder library; no DDS.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../../support/run_command.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/recorder/log_writer.hpp"
#include "fivebar/topics.h"

namespace fivebar::test {
namespace {

/// A log holding these messages on fivebar/joint_state.
std::filesystem::path joint_state_log(const std::string& name,
                                      const std::vector<std::vector<std::byte>>& messages) {
  const auto file =
      std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".db3");
  std::filesystem::remove(file);
  recorder::LogWriter writer(file, {});
  writer.add_topic(1, {fivebar_topic_names_JOINT_STATE, "fivebar::JointState", "cdr", ""});
  recorder::Batch batch;
  const std::int64_t t0 = recorder::wall_clock_ns();
  for (std::size_t i = 0; i < messages.size(); ++i) {
    batch.add(1, t0 + static_cast<std::int64_t>(i) * 1'000'000, messages[i]);
  }
  writer.commit(batch);
  writer.close();
  return file;
}

std::vector<std::byte> joint_state(std::uint64_t sequence) {
  fivebar_JointState state{};
  std::snprintf(state.robot_id, sizeof state.robot_id, "sim");
  state.sequence_number = sequence;
  return dds::serialize(state);
}

/// Bytes no JointState decodes from: a cut sample and noise.
std::vector<std::vector<std::byte>> damaged_messages() {
  std::vector<std::byte> cut = joint_state(9);
  cut.resize(cut.size() / 3);
  return {cut, std::vector<std::byte>(16, std::byte{1}), {}};
}

std::string export_command(const std::filesystem::path& file, const char* format) {
  return std::string(FIVEBAR_CLI) + " log export " + file.string() + " --topic joint_state " +
         format;
}

TEST(LogExport, LogExportThatSkipsEveryMessageExitsNonZero) {
  const auto file = joint_state_log("fivebar_export_all_damaged", damaged_messages());
  for (const char* format : {"--json", "--csv"}) {
    const auto result = run_command(export_command(file, format));
    EXPECT_EQ(result.exit_code, 1) << format << ": " << result.out;
    EXPECT_NE(result.err.find("skipped 3 of 3 messages of fivebar/joint_state: not valid "
                              "fivebar::JointState"),
              std::string::npos)
        << format << ": " << result.err;
    EXPECT_TRUE(result.out.empty()) << format << ": " << result.out;
  }
  std::filesystem::remove(file);
}

TEST(LogExport, LogExportThatSkipsSomeMessagesSaysHowMany) {
  auto messages = damaged_messages();
  messages.insert(messages.begin() + 1, {joint_state(1), joint_state(2)});
  const auto file = joint_state_log("fivebar_export_some_damaged", messages);
  const auto result = run_command(export_command(file, "--json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto samples = nlohmann::json::parse(result.out)["samples"];
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[1]["sequence_number"], 2);
  EXPECT_NE(result.err.find("skipped 3 of 5 messages of fivebar/joint_state"), std::string::npos)
      << result.err;
  std::filesystem::remove(file);
}

TEST(LogExport, AnEmptyTopicExportsNothingAndSucceeds) {
  const auto file = joint_state_log("fivebar_export_empty", {});
  const auto result = run_command(export_command(file, "--json"));
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(nlohmann::json::parse(result.out)["samples"].empty());
  EXPECT_TRUE(result.err.empty()) << result.err;
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace fivebar::test
