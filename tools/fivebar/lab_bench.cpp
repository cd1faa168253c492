#include "fivebar/lab_bench.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"

namespace fivebar::cli {
namespace {

/// The lab tests the bench runs (gtest filter): plan round trip, planner failover, plans at 20 %
/// loss, execution cuts, logging under faults.
constexpr const char* kLabFilter =
    "Lab/LabPlanning.APlanFromTheClientPcIsTheLoopbackPlan/*:"
    "Lab/LabPlanning.PlannerFailoverAnswersEveryCallRightOrSaysWhy/*:"
    "Lab/LabPlanning.EveryCallIsAnsweredAtTwentyPercentUdpLossOnTheClientPc/*:"
    "Lab/LabExecution.*:Lab/LabLogging.*";
const std::vector<std::string> kConfigs{"multicast", "unicast"};

/// One LAB-FIGURE line: its test (`Suite.Name`, the config suffix included) and values.
struct FigureLine {
  std::string test;
  std::string config;
  std::map<std::string, double> values;
};

FigureLine parse_figure_line(const std::string& line) {
  FigureLine figure;
  std::istringstream words(line.substr(line.find(' ') + 1));
  for (std::string word; words >> word;) {
    const auto equals = word.find('=');
    if (equals == std::string::npos) continue;
    const std::string name = word.substr(0, equals);
    const std::string value = word.substr(equals + 1);
    if (name == "test") {
      figure.test = value;
    } else if (name == "config") {
      figure.config = value;
    } else {
      figure.values[name] = std::strtod(value.c_str(), nullptr);
    }
  }
  return figure;
}

/// The figures of the tests, looked up by a part of the test's name and the config.
class FigureTable {
 public:
  explicit FigureTable(std::vector<FigureLine> lines) : lines_(std::move(lines)) {}

  /// `name` of the first test whose name holds `test`, run with `config`; nullptr when none.
  const double* find(const std::string& test, const std::string& config,
                     const std::string& name) const {
    for (const FigureLine& line : lines_) {
      if (line.config != config || line.test.find(test) == std::string::npos) continue;
      const auto value = line.values.find(name);
      if (value != line.values.end()) return &value->second;
    }
    return nullptr;
  }
  /// The values of `names` joined by " / " ("-" for one missing): 3 significant digits, whole
  /// from 100 on.
  std::string cell(const std::string& test, const std::string& config,
                   const std::vector<std::string>& names) const {
    std::string text;
    for (const std::string& name : names) {
      if (!text.empty()) text += " / ";
      const double* value = find(test, config, name);
      char number[32] = "-";
      if (value != nullptr) {  // counts whole, times to 3 significant digits
        std::snprintf(number, sizeof number, std::abs(*value) >= 100.0 ? "%.0f" : "%.3g", *value);
      }
      text += number;
    }
    return text;
  }

 private:
  std::vector<FigureLine> lines_;
};

/// A row of the table: `names` of the test whose name holds `test`, with "{config}" replaced by
/// the column's config; `only`: of that config alone ("-" in the other column).
struct Row {
  std::string figure;
  std::string test;
  std::vector<std::string> names;
  std::string only = {};
};

std::string markdown(const FigureTable& table, int cycles) {
  const std::string failover = "PlannerFailover";
  const std::string cut = "ThroughACut/{config}_";
  const std::string log = "LabLogging.";
  const std::vector<Row> rows{
      {"plan round trip across the bridge / on loopback, median (ratio) [s]",
       "APlanFromTheClient",
       {"round_trip_median_s", "loopback_round_trip_median_s", "lab_over_loopback"}},
      {"pc1's planner (the claimant) killed: pc3's answers after, median / max [s]",
       failover,
       {"failover_median_s", "failover_max_s"}},
      {"pc1's planner restarted: it answers after, median / max [s]",
       failover,
       {"restart_median_s", "restart_max_s"}},
      {"pc3's planner killed: pc1's answers after, median / max [s]",
       failover,
       {"other_killed_median_s", "other_killed_max_s"}},
      {"pc3's planner restarted: ready after, median / max [s]",
       failover,
       {"other_ready_median_s", "other_ready_max_s"}},
      {"plan calls answered / failed / wrong per 1000",
       failover,
       {"answered_per_1000", "failed_per_1000", "wrong_per_1000"}},
      {"plan calls in all / answered by two planners",
       failover,
       {"calls", "answered_by_two_planners"}},
      {"plan calls at 20 % UDP loss on the client's PC: median / max [s] (10 calls)",
       "TwentyPercentUdpLoss",
       {"latency_median_s", "latency_max_s"}},
      {"execd's PC cut 1 s in a motion: status back / result known after the link [s]",
       cut + "1s",
       {"status_back_after_s", "result_known_after_s"},
       "multicast"},
      {"execd's PC cut 3 s in a motion: status back / result known after the link [s]",
       cut + "3s",
       {"status_back_after_s", "result_known_after_s"}},
      {"execd's PC cut 10 s in a motion: status back / result known after the link [s]",
       cut + "10s",
       {"status_back_after_s", "result_known_after_s"}},
      {"logd's PC at 10 % UDP loss (2 s): joint states lost per s / lost in the 1.5 s after",
       log,
       {"loss10_lost_per_s", "loss10_lost_after"}},
      {"logd's PC at 30 % UDP loss (2 s): joint states lost per s / lost in the 1.5 s after",
       log,
       {"loss30_lost_per_s", "loss30_lost_after"}},
      {"logd's PC cut 3 s: joint states lost per s of cut / lost in the 1.5 s after",
       log,
       {"cut_lost_per_s", "cut_lost_after"}},
      {"log of the three faults: recorded / missing in the file / lost in `fivebar log info`",
       log,
       {"recorded", "lost_in_file", "lost_in_info"}},
  };
  std::ostringstream out;
  out << "# Virtual lab figures (`fivebar bench lab`, " << cycles
      << " kill -9/restart cycles of each plannerd)\n\n"
      << "Each fault once per lab template unless said; times from the fault's end or the "
         "restart. Produced by `fivebar bench lab` (tests/lab, docs/lab.md).\n\n"
      << "| figure | multicast | unicast |\n| --- | --- | --- |\n";
  for (const Row& row : rows) {
    out << "| " << row.figure;
    for (const std::string& config : kConfigs) {
      std::string test = row.test;
      if (const auto at = test.find("{config}"); at != std::string::npos)
        test.replace(at, std::string("{config}").size(), config);
      const bool of_config = row.only.empty() || row.only == config;
      out << " | " << (of_config ? table.cell(test, config, row.names) : "-");
    }
    out << " |\n";
  }
  return out.str();
}

}  // namespace

void run_lab_bench(const std::filesystem::path& out_dir, const std::filesystem::path& lab_tests,
                   int cycles) {
  if (cycles < 1) throw UsageError("--cycles must be at least 1");
  if (!std::filesystem::is_regular_file(lab_tests)) {
    throw UsageError(lab_tests.string() +
                     " does not exist: build the tests (-DFIVEBAR_BUILD_TESTS=ON, target test_lab) "
                     "or pass --lab-tests");
  }
  const std::string command = "FIVEBAR_LAB_CYCLES=" + std::to_string(cycles) + " '" +
                              lab_tests.string() + "' --gtest_filter='" + kLabFilter + "' 2>&1";
  std::FILE* output = ::popen(command.c_str(), "r");
  if (output == nullptr) throw CommandFailed("cannot run " + lab_tests.string());
  std::vector<FigureLine> figures;
  std::string raw;
  std::string line;
  for (int c = std::fgetc(output); c != EOF; c = std::fgetc(output)) {
    if (c != '\n') {
      line += static_cast<char>(c);
      continue;
    }
    if (line.starts_with("LAB-FIGURE ")) {
      figures.push_back(parse_figure_line(line));
      raw += line + "\n";
    } else if (line.starts_with("[ RUN") || line.starts_with("[       OK") ||
               line.starts_with("[  FAILED") || line.starts_with("[  SKIPPED")) {
      std::cerr << line << "\n";  // progress
    }
    line.clear();
  }
  const int status = ::pclose(output);
  const std::string table = markdown(FigureTable(std::move(figures)), cycles);
  std::cout << table;
  std::filesystem::create_directories(out_dir);
  std::ofstream(out_dir / "lab-figures.md") << table;
  std::ofstream(out_dir / "lab-figures.txt") << raw;
  std::cerr << "fivebar bench lab: wrote " << (out_dir / "lab-figures.md").string() << "\n";
  if (status != 0) throw CommandFailed("a lab test failed (" + lab_tests.string() + ")");
}

}  // namespace fivebar::cli
