// `--config FILE` of every service (service::YamlConfig through CLI11): the options of
// services/common plus options of each kind the services take (a repeatable string, a checked
// count, a checked range, numbers). Any file either parses or is refused with CLI::ParseError,
// which run_service turns into exit status 2.
#include <CLI/CLI.hpp>

#include "common/service_options.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fivebar::fuzz::ScratchFile file(".yaml");
  CLI::App app{"fuzz"};
  fivebar::services::CommonOptions common;
  std::vector<std::string> robots{"dextar"};
  unsigned workers = 2;
  double idle_spin_us = 400.0;
  double timeout = 10.0;
  std::string cache_dir;
  fivebar::services::add_common_options(app, common);
  app.add_option("--robot", robots)->capture_default_str();
  app.add_option("--workers", workers)->check(CLI::PositiveNumber);
  app.add_option("--idle-spin-us", idle_spin_us)->check(CLI::Range(0.0, 10000.0));
  app.add_option("--default-timeout", timeout);
  app.add_option("--cache-dir", cache_dir);
  const std::string path = file.write(data, size).string();
  try {
    app.parse(std::vector<std::string>{path, "--config"});  // CLI11 takes the arguments reversed
  } catch (const CLI::ParseError&) {
  }
  return 0;
}
