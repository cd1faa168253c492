// `fivebar bench SUITE [-- google-benchmark flags]`: runs the Google Benchmark suites linked into
// the CLI whose names start with SUITE/.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"

namespace fivebar::cli {
namespace {

struct BenchOptions {
  std::string suite;
  std::vector<std::string> benchmark_flags;
};

void run_bench(const BenchOptions& options) {
  std::vector<std::string> arguments{"fivebar-bench", "--benchmark_filter=^" + options.suite + "/"};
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
      "bench", "run a benchmark suite (kinematics); flags after -- go to Google Benchmark");
  command->add_option("SUITE", options->suite, "suite name")
      ->required()
      ->check(CLI::IsMember({"kinematics", "nlp"}));
  command->add_option("benchmark_flags", options->benchmark_flags,
                      "Google Benchmark flags, e.g. -- --benchmark_repetitions=5");
  command->callback([options] { run_bench(*options); });
}

}  // namespace fivebar::cli
