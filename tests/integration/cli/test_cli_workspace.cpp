// `fivebar workspace` and `fivebar path`, run as a person would run them.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "../../support/run_command.hpp"
#include "fivebar/kinematics/five_bar.hpp"

namespace {

using fivebar::test::read_all;
using fivebar::test::run_command;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string cli(const std::string& arguments) {
  return std::string(FIVEBAR_CLI) + " " + arguments;
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("fivebar_ws_" + std::to_string(::getpid()) + "_" + name);
}

const std::string kMove4 = std::string(FIVEBAR_SOURCE_DIR) + "/deploy/obstacles/move4.yaml";

TEST(CliWorkspace, ExportMapWritesTheDocumentedFormat) {
  const auto file = temp_file("map.json");
  const auto result =
      run_command(cli("workspace --export-map " + file.string() + " --resolution-deg 2"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(read_all(file));
  std::filesystem::remove(file);
  const double r = doc["resolution"].get<double>();
  EXPECT_NEAR(r, 2.0 * kDeg, 1e-15);
  const int n1 = doc["size"][0].get<int>();
  const int n3 = doc["size"][1].get<int>();
  ASSERT_EQ(n1, 180);
  ASSERT_EQ(n3, 180);
  const std::string states = doc["states"];
  ASSERT_EQ(states.size(), std::size_t(n1) * n3);
  EXPECT_EQ(states.find_first_not_of("FRB"), std::string::npos);
  // Character i1 * n3 + i3 is the verdict at q = origin + i * resolution.
  const fivebar::kinematics::FiveBar five_bar(fivebar::model::dextar());
  const double q1_0 = doc["origin"][0].get<double>();
  const double q3_0 = doc["origin"][1].get<double>();
  for (int i1 = 0; i1 < n1; i1 += 7) {
    for (int i3 = 0; i3 < n3; i3 += 5) {
      const auto verdict = five_bar.interference({q1_0 + i1 * r, q3_0 + i3 * r});
      ASSERT_EQ(states[std::size_t(i1) * n3 + i3], static_cast<char>(verdict.state))
          << i1 << "," << i3;
    }
  }
}

TEST(CliWorkspace, ObstaclesAddBlockedCells) {
  const auto plain = run_command(cli("workspace --json"));
  const auto blocked = run_command(cli("workspace --json --obstacles " + kMove4));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  ASSERT_EQ(blocked.exit_code, 0) << blocked.err;
  const auto a = nlohmann::json::parse(plain.out);
  const auto b = nlohmann::json::parse(blocked.out);
  EXPECT_GT(b["blocked"].get<int>(), a["blocked"].get<int>());
  EXPECT_GT(a["boxes"].get<int>(), 100);
  EXPECT_GT(a["edges"].get<int>(), a["boxes"].get<int>());
}

TEST(CliWorkspace, AreaJsonHasTheDocumentedKeys) {
  const auto dextar = run_command(cli("workspace --area --json"));
  const auto rp5ah = run_command(cli("workspace --area --json --robot rp5ah"));
  ASSERT_EQ(dextar.exit_code, 0) << dextar.err;
  ASSERT_EQ(rp5ah.exit_code, 0) << rp5ah.err;
  const auto d = nlohmann::json::parse(dextar.out);
  const auto r = nlohmann::json::parse(rp5ah.out);
  double sum = 0.0;
  for (const char* mode : {"--", "-+", "+-", "++"}) sum += d["per_mode_mm2"][mode].get<double>();
  EXPECT_GE(sum, d["total_mm2"].get<double>());
  EXPECT_GE(d["total_mm2"].get<double>(), d["single_mode_best_mm2"].get<double>());
  EXPECT_LT(r["total_mm2"].get<double>(), d["total_mm2"].get<double>());
  EXPECT_EQ(r["per_mode_mm2"]["--"].get<double>(), 0.0);
  EXPECT_GE(d["with_restricted"]["total_mm2"].get<double>(), d["total_mm2"].get<double>());
}

TEST(CliWorkspace, ExportLociWritesPolylines) {
  const auto file = temp_file("loci.json");
  const auto result = run_command(cli("workspace --export-loci " + file.string()));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(read_all(file));
  std::filesystem::remove(file);
  for (const char* type : {"type1", "type2"}) {
    ASSERT_FALSE(doc[type]["joint"].empty()) << type;
    EXPECT_EQ(doc[type]["joint"][0][0].size(), 2u);
  }
  EXPECT_FALSE(doc["type1"]["cartesian"].empty());
}

TEST(CliWorkspace, BadInputExitsWithStatus2) {
  const auto bad = temp_file("bad.yaml");
  {
    std::ofstream file(bad);
    file << "obstacles:\n  - circle: {centre: [0, 0.3], radius: -0.01}\n";
  }
  auto result = run_command(cli("workspace --obstacles " + bad.string()));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("radius must be positive"), std::string::npos) << result.err;
  std::filesystem::remove(bad);
  result = run_command(cli("workspace --resolution-deg 0"));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("--resolution-deg"), std::string::npos);
  result = run_command(cli("workspace --obstacles /nonexistent.yaml"));
  EXPECT_EQ(result.exit_code, 2);
  result = run_command(cli("path --from 1,x --to 0,0.3"));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("--from must be X,Y"), std::string::npos);
  result = run_command(cli("path --from 0,0.3 --to 0.1,0.3 --start-mode ab"));
  EXPECT_EQ(result.exit_code, 2);
}

TEST(CliPath, Move4JsonListsTheCandidatesWithWaypoints) {
  const auto result =
      run_command(cli("path --from -180,300 --to 180,300 --mm --json --obstacles " + kMove4));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(result.out);
  EXPECT_EQ(doc["status"], "ok");
  ASSERT_FALSE(doc["best"].is_null());
  ASSERT_GE(doc["candidates"].size(), 9u);
  ASSERT_LE(doc["candidates"].size(), 36u);
  const fivebar::kinematics::FiveBar five_bar(fivebar::model::dextar());
  for (const auto& candidate : doc["candidates"]) {
    EXPECT_EQ(candidate["turns"].size(), 2u);
    const auto goal = candidate["goal"];
    const auto c = five_bar.direct({goal[0].get<double>(), goal[1].get<double>()});
    ASSERT_TRUE(c);
    EXPECT_NEAR(c->x(), 0.18, 1e-9);
    EXPECT_NEAR(c->y(), 0.30, 1e-9);
    if (candidate["status"] == "ok") {
      EXPECT_GE(candidate["waypoints"].size(), 2u);
      EXPECT_EQ(candidate["waypoints"].back(), goal);
      EXPECT_EQ(candidate["waypoints"].front(), doc["start"]);
    }
  }
}

TEST(CliPath, GoalInsideAnObstacleIsUnreachable) {
  const auto result =
      run_command(cli("path --from -180,300 --to 0,350 --mm --json --obstacles " + kMove4));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto doc = nlohmann::json::parse(result.out);
  EXPECT_EQ(doc["status"], "unreachable");
  EXPECT_NE(doc["message"].get<std::string>().find("wall"), std::string::npos);
  const auto text = run_command(cli("path --from -180,300 --to 0,350 --mm --obstacles " + kMove4));
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("unreachable"), std::string::npos);
}

}  // namespace
