// `fivebar bench SUITE [-- google-benchmark flags]`: runs the Google Benchmark suites linked into
// the CLI whose names start with SUITE/.
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
#include "fivebar/jerk_bench.hpp"
#include "fivebar/lab_bench.hpp"
#include "fivebar/limit_bench.hpp"
#include "fivebar/loop_bench.hpp"
#include "fivebar/thesis_bench.hpp"

namespace fivebar::cli {
namespace {

struct BenchOptions {
  std::string suite;
  std::vector<std::string> benchmark_flags;
  std::string out_dir = "out/thesis";
  std::string deploy_dir = FIVEBAR_DEPLOY_DIR;
  double seconds = 60.0;
  std::string lab_tests = FIVEBAR_LAB_TESTS;
  int cycles = 20;
  int moves = 200;
};

/// Suites whose benchmarks talk DDS (they start services or participants).
bool uses_dds(const std::string& suite) {
  return suite == "dds" || suite == "logger" || suite == "mesh" || suite == "security" ||
         suite == "bridge";
}

/// Benchmarks run on loopback only (DESIGN.md §7): without CYCLONEDDS_URI, Cyclone would use the
/// host's network interfaces and multicast, so it is set to the deploy directory's loopback
/// configuration. A DDS suite refuses to run when that file is missing.
void select_loopback_config(const BenchOptions& options) {
  if (const char* uri = ::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') return;
  const std::filesystem::path config =
      std::filesystem::path(options.deploy_dir) / "cyclonedds" / "loopback.xml";
  if (!std::filesystem::is_regular_file(config)) {
    if (!uses_dds(options.suite)) return;
    throw UsageError(
        "CYCLONEDDS_URI is not set and " + config.string() +
        " does not exist: set CYCLONEDDS_URI to a loopback configuration or pass --deploy");
  }
  const std::string uri = "file://" + std::filesystem::absolute(config).string();
  // Before any participant, and inherited by the services the suites start.
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  std::fprintf(stderr, "fivebar bench: CYCLONEDDS_URI was not set; using %s (loopback only)\n",
               uri.c_str());
}

void run_bench(const BenchOptions& options) {
  select_loopback_config(options);
  if (options.suite == "thesis") {
    run_thesis_bench(options.out_dir, options.deploy_dir);
    return;
  }
  if (options.suite == "loop") {
    run_loop_bench(options.seconds);
    return;
  }
  if (options.suite == "limit") {
    run_limit_bench(options.out_dir, options.deploy_dir);
    return;
  }
  if (options.suite == "jerk") {
    run_jerk_bench(options.out_dir, options.deploy_dir, options.moves);
    return;
  }
  if (options.suite == "lab") {
    run_lab_bench(options.out_dir, options.lab_tests, options.cycles);
    return;
  }
  const bool list = options.suite == "list";
  std::vector<std::string> arguments{
      "fivebar-bench",
      list ? "--benchmark_list_tests=true" : "--benchmark_filter=^" + options.suite + "/"};
  arguments.insert(arguments.end(), options.benchmark_flags.begin(), options.benchmark_flags.end());
  std::vector<char*> argv;
  for (auto& argument : arguments) argv.push_back(argument.data());
  int argc = static_cast<int>(argv.size());
  benchmark::Initialize(&argc, argv.data());
  if (benchmark::ReportUnrecognizedArguments(argc, argv.data())) {
    throw UsageError("unrecognized benchmark flags");
  }
  if (benchmark::RunSpecifiedBenchmarks() == 0) {
    throw UsageError("no benchmark in suite '" + options.suite + "'");
  }
  benchmark::Shutdown();
}

}  // namespace

void register_bench_command(CLI::App& app) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* command = app.add_subcommand(
      "bench",
      "run a benchmark suite (`fivebar bench list` names them; flags after -- go to Google "
      "Benchmark), `fivebar bench thesis`: the thesis's tables regenerated with our methods, "
      "`fivebar bench limit`: the time-optimal planner against an independent optimum, `fivebar "
      "bench jerk`: time-optimal durations with and without the jerk limit, `fivebar "
      "bench loop`: the execd control loop's lateness beside a bare sleeping loop, or `fivebar "
      "bench lab`: the virtual lab's faults measured (root)");
  command->add_option("SUITE", options->suite, "suite name, list, thesis, limit, jerk, loop or lab")
      ->required();
  command->add_option("--seconds", options->seconds, "loop: how long both loops run [s]")
      ->capture_default_str();
  command
      ->add_option("--out", options->out_dir, "thesis, limit, jerk, lab: directory of the report")
      ->capture_default_str();
  command
      ->add_option(
          "--deploy", options->deploy_dir,
          "the deploy/ directory: obstacles (thesis, limit, jerk), cyclonedds/loopback.xml "
          "(every suite, when CYCLONEDDS_URI is not set)")
      ->capture_default_str();
  command->add_option("--lab-tests", options->lab_tests, "lab: the test_lab program of a build")
      ->capture_default_str();
  command->add_option("--cycles", options->cycles, "lab: kill -9/restart cycles of each plannerd")
      ->capture_default_str();
  command->add_option("--moves", options->moves, "jerk: how many seeded random moves")
      ->capture_default_str();
  command->add_option("benchmark_flags", options->benchmark_flags,
                      "Google Benchmark flags, e.g. -- --benchmark_repetitions=5");
  command->callback([options] { run_bench(*options); });
}

}  // namespace fivebar::cli
