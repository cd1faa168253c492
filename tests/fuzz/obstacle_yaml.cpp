// Obstacle YAML (deploy/obstacles/*.yaml, `fivebar obstacles set`, `--obstacles FILE`): any text
// either loads as a set or is refused with workspace::ObstacleError.
#include "fivebar/workspace/obstacles.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    static_cast<void>(
        fivebar::workspace::obstacles_from_yaml(fivebar::fuzz::text_of(data, size), "fuzz.yaml"));
  } catch (const fivebar::workspace::ObstacleError&) {
  }
  return 0;
}
