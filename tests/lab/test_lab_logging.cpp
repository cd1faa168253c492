// Logging under faults in the virtual lab (issue 20): fivebar-logd on pc1 records the 1 kHz joint
// states of fivebar-execd on pc2 through 10 % and 30 % UDP loss on pc1 and a 3 s cut of pc1, the
// test on pc4 following logd's status and execd's joint states. Both lab templates. Domains 67-68.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "lab_mesh.hpp"
#include "run_log_reading.hpp"

namespace fivebar::test::lab {
namespace {

/// A fault on logd's PC: UDP loss, or (loss_percent 0) a cut.
struct LogFault {
  std::string name;
  int loss_percent = 0;
  double seconds = 0.0;
};
const std::vector<LogFault> kLogFaults{{"loss10", 10, 2.0}, {"loss30", 30, 2.0}, {"cut", 0, 3.0}};

/// The newest joint state sequence number of execd, as pc4 sees it.
class JointSequence {
 public:
  explicit JointSequence(const dds::Participant& participant)
      : topic_(participant, fivebar_topic_names_JOINT_STATE),
        reader_(participant, topic_, dds::reader_qos(dds::Profile::State)) {}
  std::uint64_t now() {
    for (int i = 0; i < 100 && !reader_.wait_for_data(DDS_MSECS(100)); ++i) {
    }
    std::uint64_t newest = 0;
    while (reader_.take(buffer_).count > 0) {
      for (std::size_t i = 0; i < buffer_.size(); ++i) {
        if (buffer_.valid(i)) newest = std::max(newest, buffer_[i].sequence_number);
      }
    }
    EXPECT_GT(newest, 0u) << "no joint state from execd";
    return newest;
  }

 private:
  dds::Topic<fivebar_JointState> topic_;
  dds::Reader<fivebar_JointState> reader_;
  dds::SampleBuffer<fivebar_JointState> buffer_{64};
};

/// Sequence numbers in (after, upto] that are missing from the sorted `recorded`.
std::uint64_t missing_between(const std::vector<std::uint64_t>& recorded, std::uint64_t after,
                              std::uint64_t upto) {
  const auto first = std::upper_bound(recorded.begin(), recorded.end(), after);
  const auto last = std::upper_bound(recorded.begin(), recorded.end(), upto);
  return (upto - after) - static_cast<std::uint64_t>(last - first);
}

class LabLogging : public LabTest {};

// Each fault in turn, 1.5 s of clean network after each: what the file misses is counted as lost
// in its metadata and by `fivebar log info`, every sample committed before a fault is in the file,
// and recording goes on after each (samples published after its end are in the file).
TEST_P(LabLogging, LossAndACutAreCountedNothingCommittedIsLostAndRecordingGoesOn) {
  LabMesh mesh(GetParam(), 67 + GetParam().index);
  const auto logs = mesh.dir() / "logs";
  std::filesystem::create_directories(logs);
  StatusWatcher status(mesh.participant());
  JointSequence published(mesh.participant());
  auto execd = mesh.ready("pc2", "fivebar-execd", {}, "execd");
  auto logd =
      mesh.ready("pc1", "fivebar-logd",
                 {"--dir", logs.string(), "--topics", fivebar_topic_names_JOINT_STATE}, "logd");
  const auto joint = fivebar_topic_names_JOINT_STATE;
  ASSERT_TRUE(status.wait([&](const auto&) { return status.committed(joint) >= 500; },
                          std::chrono::seconds(20)));
  struct Window {
    std::uint64_t from = 0;  ///< execd's sequence when the fault began
    std::uint64_t to = 0;    ///< ... when it ended
  };
  std::vector<Window> windows;
  std::uint64_t committed_before_faults = 0;
  for (const LogFault& fault : kLogFaults) {
    status.wait([](const auto&) { return false; }, std::chrono::milliseconds(200));
    committed_before_faults = std::max(committed_before_faults, status.committed(joint));
    Window window{published.now(), 0};
    if (fault.loss_percent > 0) {
      mesh.net().drop_udp("pc1", fault.loss_percent);
    } else {
      mesh.net().cut("pc1");
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(fault.seconds));
    if (fault.loss_percent > 0) {
      mesh.net().stop_dropping("pc1");
    } else {
      mesh.net().reconnect("pc1");
    }
    window.to = published.now();
    windows.push_back(window);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  }
  const std::uint64_t last_published = published.now();
  EXPECT_EQ(logd->stop(), 0) << logd->log_text();

  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(logs)) files.push_back(entry.path());
  ASSERT_EQ(files.size(), 1u);
  const recorder::LogReader log(files[0]);
  std::vector<std::uint64_t> recorded = joint_sequence(log);
  ASSERT_FALSE(recorded.empty());
  ASSERT_TRUE(std::is_sorted(recorded.begin(), recorded.end()));
  EXPECT_GE(recorded.size(), committed_before_faults);
  const std::uint64_t missing =
      recorded.back() - recorded.front() + 1 - static_cast<std::uint64_t>(recorded.size());

  const CommandResult info =
      run_command(std::string(FIVEBAR_CLI) + " log info --json " + files[0].string(), 60);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json json = nlohmann::json::parse(info.out);
  EXPECT_GE(json["lost"].get<std::uint64_t>(), missing) << json;
  for (const auto& topic : json["topics"]) {
    if (topic["name"] != joint) continue;
    EXPECT_EQ(topic["count"].get<std::uint64_t>(), recorded.size());
    EXPECT_GE(topic["lost"].get<std::uint64_t>(), missing) << topic;
  }

  Figures figures;
  figures.add("recorded", static_cast<double>(recorded.size()))
      .add("lost_in_file", static_cast<double>(missing))
      .add("lost_in_info", json["lost"].get<double>());
  for (std::size_t i = 0; i < kLogFaults.size(); ++i) {
    const Window& window = windows[i];
    const auto next = i + 1 < windows.size() ? windows[i + 1].from : last_published;
    // Recording went on: samples published after the fault's end are in the file.
    EXPECT_GT(recorded.size() - static_cast<std::size_t>(
                                    std::upper_bound(recorded.begin(), recorded.end(), window.to) -
                                    recorded.begin()),
              0u)
        << kLogFaults[i].name;
    figures
        .add(kLogFaults[i].name + "_lost_per_s",
             static_cast<double>(missing_between(recorded, window.from, window.to)) /
                 kLogFaults[i].seconds)
        .add(kLogFaults[i].name + "_lost_after",
             static_cast<double>(missing_between(recorded, window.to, next)));
  }
  figures.print(GetParam().name);
}

INSTANTIATE_TEST_SUITE_P(Lab, LabLogging, ::testing::ValuesIn(kLabConfigs), config_name);

}  // namespace
}  // namespace fivebar::test::lab
