// `fivebar ik X Y` and `fivebar dk Q1 Q3`.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::cli {
namespace {

using kinematics::FiveBar;
using kinematics::Joints;
using kinematics::Vec2;

struct IkOptions {
  CommonOptions common;
  double x = 0.0;
  double y = 0.0;
};

struct DkOptions {
  CommonOptions common;
  double q1 = 0.0;
  double q3 = 0.0;
};

void run_ik(const IkOptions& options) {
  const Units& units = options.common.units;
  const FiveBar five_bar(load_robot_option(options.common.robot));
  const Vec2 point(units.length_in(finite_or_throw(options.x, "X")),
                   units.length_in(finite_or_throw(options.y, "Y")));
  const auto solutions = five_bar.inverse_all(point);

  if (options.common.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& solution : solutions) {
      const auto verdict = five_bar.interference(solution.q);
      list.push_back({{"mode", std::string(model::to_string(solution.mode))},
                      {"q", {solution.q[0], solution.q[1]}},
                      {"valid", solution.valid},
                      {"allowed", five_bar.robot().allows(solution.mode)},
                      {"state", kinematics::to_string(verdict.state)},
                      {"reason", kinematics::to_string(verdict.reason)}});
    }
    print_json({{"solutions", list}});
    return;
  }
  std::printf("%s, C = (%g, %g) %s\n", five_bar.robot().name.c_str(), units.length_out(point.x()),
              units.length_out(point.y()), units.length_unit());
  if (solutions.empty()) {
    std::printf("  out of reach: no working mode reaches this point\n");
    return;
  }
  for (const auto& solution : solutions) {
    const auto verdict = five_bar.interference(solution.q);
    std::printf("  %s  q1 = %10.4f  q3 = %10.4f %s  %-7s  %-10s %s\n",
                std::string(model::to_string(solution.mode)).c_str(),
                units.angle_out(solution.q[0]), units.angle_out(solution.q[1]), units.angle_unit(),
                solution.valid ? "valid" : "invalid",
                solution.valid ? std::string(kinematics::to_string(verdict.state)).c_str() : "-",
                solution.valid ? std::string(kinematics::to_string(verdict.reason)).c_str()
                               : "(positive assembly mode does not reach it)");
  }
}

void run_dk(const DkOptions& options) {
  const Units& units = options.common.units;
  const FiveBar five_bar(load_robot_option(options.common.robot));
  const Joints q(units.angle_in(finite_or_throw(options.q1, "Q1")),
                 units.angle_in(finite_or_throw(options.q3, "Q3")));
  const auto tool = five_bar.direct(q);
  const auto mode = five_bar.working_mode(q);
  const auto verdict = five_bar.interference(q);

  if (options.common.json) {
    nlohmann::json document;
    document["assembly_positive"] =
        tool ? nlohmann::json{{"x", tool->x()}, {"y", tool->y()}} : nlohmann::json(nullptr);
    document["mode"] = mode ? nlohmann::json(std::string(model::to_string(*mode))) : nullptr;
    document["distal_angle"] = tool ? nlohmann::json(verdict.distal_angle) : nullptr;
    document["proximal_gap"] = verdict.proximal_gap;
    document["state"] = kinematics::to_string(verdict.state);
    document["reason"] = kinematics::to_string(verdict.reason);
    print_json(document);
    return;
  }
  std::printf("%s, q = (%g, %g) %s\n", five_bar.robot().name.c_str(), units.angle_out(q[0]),
              units.angle_out(q[1]), units.angle_unit());
  if (!tool) {
    std::printf("  disassembled: the distal links cannot meet\n");
  } else {
    std::printf("  C = (%.6g, %.6g) %s, mode %s, distal angle %.4f %s\n",
                units.length_out(tool->x()), units.length_out(tool->y()), units.length_unit(),
                std::string(model::to_string(*mode)).c_str(), units.angle_out(verdict.distal_angle),
                units.angle_unit());
  }
  std::printf("  proximal gap %.6g %s, %s %s\n", units.length_out(verdict.proximal_gap),
              units.length_unit(), std::string(kinematics::to_string(verdict.state)).c_str(),
              std::string(kinematics::to_string(verdict.reason)).c_str());
}

}  // namespace

void register_kinematics_commands(CLI::App& app) {
  auto ik = std::make_shared<IkOptions>();
  CLI::App* ik_command =
      app.add_subcommand("ik", "inverse kinematics: joint angles of every working mode");
  ik_command->add_option("X", ik->x, "end-effector x (m, or mm with --mm)")->required();
  ik_command->add_option("Y", ik->y, "end-effector y (m, or mm with --mm)")->required();
  add_common_options(*ik_command, ik->common);
  ik_command->callback([ik] { run_ik(*ik); });

  auto dk = std::make_shared<DkOptions>();
  CLI::App* dk_command =
      app.add_subcommand("dk", "direct kinematics in the positive assembly mode");
  dk_command->add_option("Q1", dk->q1, "motor 1 angle (rad, or deg with --deg)")->required();
  dk_command->add_option("Q3", dk->q3, "motor 2 angle (rad, or deg with --deg)")->required();
  add_common_options(*dk_command, dk->common);
  dk_command->callback([dk] { run_dk(*dk); });
}

}  // namespace fivebar::cli
