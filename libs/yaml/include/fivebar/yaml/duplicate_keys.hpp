#pragma once

// Rules every YAML reader of the tree shares. yaml-cpp 0.7 keeps both entries of a key given
// twice in a mapping and answers node[key] with the first, so a repeated key is silently ignored:
// every reader refuses it instead, with the same message.

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>

namespace fivebar::yaml {

/// A key that a mapping of the document gives twice.
struct DuplicateKey {
  std::string key;
  int line = 0;        ///< 1-based line of the repetition
  int first_line = 0;  ///< 1-based line where the key was first given

  /// "source:line: key 'x' given twice (first at line N)".
  std::string describe(const std::string& source) const;
};

/// The earliest repeated key (by line) of any mapping in the document, or none. Keys are compared
/// by their text, as the readers look them up; an alias is walked once, however often it is used.
std::optional<DuplicateKey> find_duplicate_key(const YAML::Node& root);

}  // namespace fivebar::yaml
