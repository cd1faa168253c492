// Decoding recorded samples (serialized CDR) of the contract's types into JSON, for
// `fivebar log export` and `fivebar log plot`.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/dds/serialized.hpp"
#include "fivebar/execution.h"

namespace fivebar::cli {

/// A decoded sample: fields in declaration order, SI units, enums by name, fixed arrays as arrays.
using DecodedSample = nlohmann::ordered_json;

/// Decodes serialized bytes of one type; nullopt when the bytes are not valid CDR of it.
using Decoder = std::function<std::optional<DecodedSample>(dds::SerializedView bytes)>;

/// The decoder of a type name (e.g. fivebar::JointState), nullptr when export does not know it.
const Decoder* find_decoder(std::string_view type_name);
/// The type names find_decoder knows, for messages.
std::vector<std::string> decodable_types();

/// Parts of an ExecutionStatus as export writes them, for the live views (monitor, control show).
DecodedSample loop_timing_json(const fivebar_LoopTiming& timing);
DecodedSample control_holder_json(const fivebar_ControlHolder& holder);

/// One CSV line per sample: nested objects flattened as "a.b", arrays as "a_0", "a_1".
class CsvWriter {
 public:
  explicit CsvWriter(std::ostream& out) : out_(out) {}
  /// Writes the header from the first row; later rows fill those columns (missing ones empty).
  void row(const nlohmann::ordered_json& values);

 private:
  std::ostream& out_;
  std::vector<std::string> columns_;
};

}  // namespace fivebar::cli
