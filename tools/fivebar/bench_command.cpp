// `fivebar bench SUITE [-- google-benchmark flags]`: runs the Google Benchmark suites linked into
// the CLI whose names start with SUITE/.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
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
};

void run_bench(const BenchOptions& options) {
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
  const bool list = options.suite == "list";
  std::vector<std::string> arguments{"fivebar-bench",
                                     list ? "--benchmark_list_tests=true"
                                          : "--benchmark_filter=^" + options.suite + "/"};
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
      "`fivebar bench limit`: the time-optimal planner against an independent optimum, or `fivebar "
      "bench loop`: the execd control loop's lateness beside a bare sleeping loop");
  command->add_option("SUITE", options->suite, "suite name, list, thesis, limit or loop")->required();
  command->add_option("--seconds", options->seconds, "loop: how long both loops run [s]")->capture_default_str();
  command->add_option("--out", options->out_dir, "thesis, limit: directory of the report")
      ->capture_default_str();
  command->add_option("--deploy", options->deploy_dir, "thesis, limit: the deploy/ directory (obstacles)")
      ->capture_default_str();
  command->add_option("benchmark_flags", options->benchmark_flags,
                      "Google Benchmark flags, e.g. -- --benchmark_repetitions=5");
  command->callback([options] { run_bench(*options); });
}

}  // namespace fivebar::cli
