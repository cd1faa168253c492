// The CLI's numbers and lists: an "X,Y" pair (--from, --to, --start, --goal: cli::parse_pair) and a
// comma-separated list of numbers through CLI11 (--q, --qd, --qdd of `fivebar dynamics`), then the
// finite check of each. Any text either gives numbers or is refused with cli::UsageError or
// CLI::ParseError (exit status 2).
#include <CLI/CLI.hpp>

#include <vector>

#include "fivebar/cli_support.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fivebar::fuzz::text_of(data, size);
  try {
    static_cast<void>(fivebar::cli::parse_pair(text, "--from"));
  } catch (const fivebar::cli::UsageError&) {
  }
  CLI::App app{"fuzz"};
  std::vector<double> values;
  app.add_option("--q", values)->required()->delimiter(',');
  try {
    app.parse(std::vector<std::string>{text, "--q"});  // CLI11 takes the arguments reversed
    for (const double value : values)
      static_cast<void>(fivebar::cli::finite_or_throw(value, "--q"));
  } catch (const CLI::ParseError&) {
  } catch (const fivebar::cli::UsageError&) {
  }
  return 0;
}
