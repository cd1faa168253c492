// `fivebar execute --trajectory FILE.json`: the JSON of `fivebar plan --json` read back. Any text
// either gives points or is refused with cli::UsageError (exit status 2): a parse error, more
// points than the cap (counted before the document is built), a missing or bad field.
#include "fivebar/cli_support.hpp"
#include "fivebar/plan_json.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    static_cast<void>(
        fivebar::cli::points_from_plan_text(fivebar::fuzz::text_of(data, size), "fuzz input"));
  } catch (const fivebar::cli::UsageError&) {
  }
  return 0;
}
