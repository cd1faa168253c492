#include "fivebar/yaml/duplicate_keys.hpp"

#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace fivebar::yaml {

std::string DuplicateKey::describe(const std::string& source) const {
  return source + ":" + std::to_string(line) + ": key '" + key + "' given twice (first at line " +
         std::to_string(first_line) + ")";
}

std::optional<DuplicateKey> find_duplicate_key(const YAML::Node& root) {
  std::optional<DuplicateKey> earliest;
  // An explicit stack (no recursion on deep documents); containers are told apart by the stream
  // position where they start, which an alias shares with its anchor.
  std::vector<YAML::Node> pending{root};
  std::unordered_set<std::size_t> walked;
  while (!pending.empty()) {
    const YAML::Node node = pending.back();
    pending.pop_back();
    if (!(node.IsMap() || node.IsSequence()) || !walked.insert(node.Mark().pos).second) continue;
    if (node.IsSequence()) {
      for (const auto& element : node) pending.push_back(element);
      continue;
    }
    std::unordered_map<std::string, int> first_lines;
    for (const auto& entry : node) {
      pending.push_back(entry.second);
      if (!entry.first.IsScalar()) continue;
      const int line = entry.first.Mark().line + 1;
      const auto [first, fresh] = first_lines.emplace(entry.first.Scalar(), line);
      if (!fresh && (!earliest || line < earliest->line)) {
        earliest = DuplicateKey{entry.first.Scalar(), line, first->second};
      }
    }
  }
  return earliest;
}

}  // namespace fivebar::yaml
