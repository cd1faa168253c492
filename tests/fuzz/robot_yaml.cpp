// Robot YAML (deploy/robots/*.yaml, `--robot FILE` of the CLI and the services): any text either
// loads as a robot that passes validate() or is refused with model::ModelError.
#include "fivebar/model/robot_model.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    fivebar::model::robot_from_yaml(fivebar::fuzz::text_of(data, size), "fuzz.yaml").validate();
  } catch (const fivebar::model::ModelError&) {
  }
  return 0;
}
