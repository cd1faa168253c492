#pragma once

// The robot file of issue 18: the shipped DexTAR with every length 1e308 (finite, and accepted
// until the model bounded its values).

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fivebar::test {

/// Line of the first field the model must refuse in the absurd robot file.
inline constexpr const char* kAbsurdRobotError =
    ":4: geometry.proximal_1: must lie in [0.001, 5] m";

/// Writes deploy/robots/dextar.yaml with l1..l4 and d = 1e308 into the temporary directory.
inline std::filesystem::path write_absurd_robot(const std::string& name) {
  std::ifstream in(std::filesystem::path(FIVEBAR_SOURCE_DIR) / "deploy/robots/dextar.yaml");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  for (const std::string length : {"0.230 ", "0.275 "}) {
    for (auto at = text.find(": " + length); at != std::string::npos;
         at = text.find(": " + length)) {
      text.replace(at + 2, length.size(), "1e308 ");
    }
  }
  const auto path =
      std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << text;
  return path;
}

}  // namespace fivebar::test
