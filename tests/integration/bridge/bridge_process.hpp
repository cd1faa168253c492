#pragma once

// fivebar-bridge and the node scripts that check it, as processes: what the bridge and panel
// tests share.

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "../services/mesh_fixture.hpp"

namespace fivebar::test {

/// The port the bridge logged ("serving ws://127.0.0.1:PORT"); 0 when it did not.
inline int logged_port(const ServiceProcess& bridge) {
  std::smatch match;
  const std::string log = bridge.log_text();
  if (!std::regex_search(log, match, std::regex("serving ws://[^:]+:([0-9]+)"))) return 0;
  return std::stoi(match[1]);
}

/// fivebar-bridge on `port` (0: a free one), waited for until it serves.
inline std::unique_ptr<ServiceProcess> start_bridge(Mesh& mesh, std::vector<std::string> args = {},
                                                    int port = 0) {
  args.insert(args.end(), {"--port", std::to_string(port)});
  auto bridge = mesh.start("fivebar-bridge", std::move(args), "bridge");
  EXPECT_TRUE(bridge->wait_for_log("ready: instance")) << bridge->log_text();
  return bridge;
}

/// A mesh of envd, plannerd, execd and fivebar-bridge (with `bridge_args`) on `port` (0: a free
/// one), and the port it serves.
struct BridgedMesh {
  explicit BridgedMesh(long domain, std::vector<std::string> bridge_args = {}, int bridge_port = 0)
      : mesh(domain),
        envd(mesh.envd()),
        plannerd(mesh.plannerd()),
        execd(mesh.execd()),
        bridge(start_bridge(mesh, std::move(bridge_args), bridge_port)),
        port(logged_port(*bridge)) {}

  Mesh mesh;
  std::unique_ptr<ServiceProcess> envd, plannerd, execd, bridge;
  int port;
};

/// A checker script's summary (the last line of its log that is a JSON object), once it has
/// ended with status 0.
inline nlohmann::json summary_of(ServiceProcess& checker) {
  for (int i = 0; i < 1200 && checker.running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(checker.stop(), 0) << checker.log_text();
  const std::string log = checker.log_text();
  const auto start = log.rfind("\n{");
  if (start == std::string::npos) {
    ADD_FAILURE() << "no summary from the checker: " << log;
    return {};
  }
  return nlohmann::json::parse(log.substr(start + 1), nullptr, false);
}

}  // namespace fivebar::test
