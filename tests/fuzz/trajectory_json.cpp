// `fivebar execute --trajectory FILE.json`: the JSON of `fivebar plan --json` read back. Any text
// either gives points or is refused with a JSON parse error or cli::UsageError (exit status 2).
#include <nlohmann/json.hpp>

#include "fivebar/cli_support.hpp"
#include "fivebar/plan_json.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(fivebar::fuzz::text_of(data, size));
  } catch (const nlohmann::json::exception&) {  // what load_trajectory turns into a usage error
    return 0;
  }
  try {
    static_cast<void>(fivebar::cli::points_from_plan_json(document));
  } catch (const fivebar::cli::UsageError&) {
  }
  return 0;
}
