// `fivebar dynamics --q Q1,Q3 --qd V1,V3 --qdd A1,A3`: reduced inverse dynamics at one state.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
#include "fivebar/dynamics/dynamic_model.hpp"

namespace fivebar::cli {
namespace {

struct DynamicsOptions {
  CommonOptions common;
  std::vector<double> q;
  std::vector<double> qd{0.0, 0.0};
  std::vector<double> qdd{0.0, 0.0};
};

/// A two-component option as SI radians (per second, per second squared) from the units given.
Eigen::Vector2d pair_option(const std::vector<double>& values, const char* name,
                            const Units& units) {
  if (values.size() != 2) {
    throw UsageError(std::string(name) + " takes two comma-separated values, got " +
                     std::to_string(values.size()));
  }
  return {units.angle_in(finite_or_throw(values[0], name)),
          units.angle_in(finite_or_throw(values[1], name))};
}

void run_dynamics(const DynamicsOptions& options) {
  const Units& units = options.common.units;
  const dynamics::DynamicModel model(load_robot_option(options.common.robot));
  const Eigen::Vector2d q = pair_option(options.q, "--q", units);
  const Eigen::Vector2d qd = pair_option(options.qd, "--qd", units);
  const Eigen::Vector2d qdd = pair_option(options.qdd, "--qdd", units);
  const auto terms = model.terms(q, qd);
  if (!terms.ok()) {
    char where[96];
    std::snprintf(where, sizeof where, "q = (%g, %g) %s: ", units.angle_out(q[0]),
                  units.angle_out(q[1]), units.angle_unit());
    throw UsageError(where + std::string(terms.message()));
  }
  const Eigen::Matrix2d& m = terms.value.mass;
  const Eigen::Vector2d& c = terms.value.coriolis;
  const Eigen::Vector2d tau = m * qdd + c;

  if (options.common.json) {
    print_json({{"tau", {tau[0], tau[1]}},
                {"mass_matrix", {{m(0, 0), m(0, 1)}, {m(1, 0), m(1, 1)}}},
                {"coriolis", {c[0], c[1]}}});
    return;
  }
  const char* unit = units.angle_unit();
  std::printf("%s, q = (%g, %g) %s, qd = (%g, %g) %s/s, qdd = (%g, %g) %s/s^2\n",
              model.robot().name.c_str(), units.angle_out(q[0]), units.angle_out(q[1]), unit,
              units.angle_out(qd[0]), units.angle_out(qd[1]), unit, units.angle_out(qdd[0]),
              units.angle_out(qdd[1]), unit);
  std::printf("  tau = (%.6g, %.6g) N m\n", tau[0], tau[1]);
  std::printf("  M   = [[%.6g, %.6g], [%.6g, %.6g]] kg m^2\n", m(0, 0), m(0, 1), m(1, 0), m(1, 1));
  std::printf("  c   = (%.6g, %.6g) N m\n", c[0], c[1]);
}

}  // namespace

void register_dynamics_command(CLI::App& app) {
  auto options = std::make_shared<DynamicsOptions>();
  CLI::App* command = app.add_subcommand(
      "dynamics", "inverse dynamics tau = M(q) qdd + c(q, qd) in the positive assembly mode");
  command->add_option("--q", options->q, "Q1,Q3: motor angles (rad, or deg with --deg)")
      ->required()
      ->delimiter(',');
  command->add_option("--qd", options->qd, "V1,V3: motor velocities (rad/s or deg/s), default 0,0")
      ->delimiter(',');
  command
      ->add_option("--qdd", options->qdd,
                   "A1,A3: motor accelerations (rad/s^2 or deg/s^2), default 0,0")
      ->delimiter(',');
  add_common_options(*command, options->common);
  command->callback([options] { run_dynamics(*options); });
}

}  // namespace fivebar::cli
