#include <gtest/gtest.h>

#include <string>

#include "fivebar/yaml/duplicate_keys.hpp"

namespace fivebar::yaml {
namespace {

std::optional<DuplicateKey> duplicate_in(const std::string& text) {
  return find_duplicate_key(YAML::Load(text));
}

TEST(DuplicateKeys, DocumentsWithoutRepeatsPass) {
  EXPECT_FALSE(duplicate_in(""));
  EXPECT_FALSE(duplicate_in("a: 1\nb: {a: 2, b: 3}\nc: [{a: 1}, {a: 2}]\n"));
  EXPECT_FALSE(duplicate_in("- 1\n- 1\n"));
}

TEST(DuplicateKeys, TheEarliestRepeatOfAnyMappingIsNamed) {
  const auto nested = duplicate_in("a: 1\nb:\n  x: 1\n  y: 2\n  x: 3\na: 4\n");
  ASSERT_TRUE(nested);
  EXPECT_EQ(nested->key, "x");
  EXPECT_EQ(nested->line, 5);
  EXPECT_EQ(nested->first_line, 3);
  EXPECT_EQ(nested->describe("f.yaml"), "f.yaml:5: key 'x' given twice (first at line 3)");
  const auto in_list = duplicate_in("obstacles:\n  - {name: a, circle: {}, circle: {}}\n");
  ASSERT_TRUE(in_list);
  EXPECT_EQ(in_list->key, "circle");
  EXPECT_EQ(in_list->line, 2);
  // Keys are compared by their text, as the readers look them up.
  EXPECT_TRUE(duplicate_in("'1': a\n1: b\n"));
}

TEST(DuplicateKeys, AnAliasUsedManyTimesIsWalkedOnce) {
  // Nine levels of nine aliases: 9^9 paths through a document of 80 nodes.
  std::string text = "l0: &l0 {a: 1}\n";
  for (int level = 1; level < 10; ++level) {
    const std::string previous = "*l" + std::to_string(level - 1);
    text += "l" + std::to_string(level) + ": &l" + std::to_string(level) + " [";
    for (int i = 0; i < 9; ++i) text += (i ? ", " : "") + previous;
    text += "]\n";
  }
  EXPECT_FALSE(duplicate_in(text));
  EXPECT_TRUE(duplicate_in(text + "l0: 2\n"));
}

}  // namespace
}  // namespace fivebar::yaml
