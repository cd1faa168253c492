#include "control_support.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace fivebar::control::testing {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  fields.resize(5);
  return fields;
}

/// 0 free, 1 restricted somewhere, 2 blocked, along the straight line a -> b.
int line_state(const kinematics::FiveBar& five_bar, const Joints& a, const Joints& b) {
  const int n = static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.002)) + 1;
  int worst = 0;
  for (int k = 0; k <= n; ++k) {
    const auto state = five_bar.interference(a + (b - a) * (k / static_cast<double>(n))).state;
    if (state == kinematics::CellState::Blocked) return 2;
    if (state == kinematics::CellState::Restricted) worst = 1;
  }
  return worst;
}

/// The 2 pi offset of `goal`, within a turn of `from`, with the best straight line from `from`.
Joints unwrapped_goal(const kinematics::FiveBar& five_bar, const Joints& from, const Joints& goal) {
  constexpr double kTurn = 2.0 * std::numbers::pi;
  const Joints nearest = goal + kTurn * ((from - goal) / kTurn).array().round().matrix();
  Joints best = nearest;
  int best_state = 3;
  double best_length = 1e9;
  for (int k1 = -1; k1 <= 1; ++k1) {
    for (int k3 = -1; k3 <= 1; ++k3) {
      const Joints candidate = nearest + kTurn * Joints(k1, k3);
      const int state = line_state(five_bar, from, candidate);
      const double length = (candidate - from).cwiseAbs().maxCoeff();
      if (state < best_state || (state == best_state && length < best_length - 1e-9)) {
        best = candidate;
        best_state = state;
        best_length = length;
      }
    }
  }
  if (best_state == 2) throw std::runtime_error("table 26: no free straight segment");
  return best;
}

/// The fastest straight segment a -> b that the checker accepts alone.
trajectory::Trajectory checked_segment(const Supervisor& checker, const Joints& a,
                                       const Joints& b) {
  const auto& robot = checker.controller().model().robot();
  for (double acceleration = robot.robot.max_acceleration_kinematic; acceleration > 0.05;
       acceleration *= 0.9) {
    trajectory::Trajectory segment = straight(a, b, acceleration, checker.controller().model());
    PreparedTrajectory prepared;
    const CheckResult result = checker.prepare(segment, a, false, prepared);
    if (result.ok()) return segment;
    if (result.reason != Violation::Torque && result.reason != Violation::Acceleration &&
        result.reason != Violation::Discontinuous) {
      throw std::runtime_error("table 26 segment rejected: " + result.message());
    }
  }
  throw std::runtime_error("table 26: no acceleration makes the segment acceptable");
}

}  // namespace

trajectory::Trajectory straight(const Joints& start, const Joints& goal, double acceleration,
                                const dynamics::DynamicModel& model) {
  const auto& set = model.robot().robot;
  const trajectory::JointLimits limits{set.max_velocity, acceleration, set.max_jerk};
  const trajectory::StraightLine line(start, goal, limits,
                                      trajectory::StraightLine::Shape::Smoothed);
  trajectory::SampleResult sampled =
      trajectory::sample(line, trajectory::Method::StraightLineSmooth, kPeriod, model);
  if (!sampled.ok) throw std::runtime_error("straight line not sampled: " + sampled.message);
  return std::move(sampled.trajectory);
}

trajectory::Trajectory pause(const Joints& q, double seconds) {
  trajectory::Trajectory out;
  const auto steps = static_cast<std::size_t>(std::llround(seconds / kPeriod));
  for (std::size_t k = 0; k <= steps; ++k) {
    out.points.push_back(
        {static_cast<double>(k) * kPeriod, q, Vec2::Zero(), Vec2::Zero(), Vec2::Zero()});
  }
  return out;
}

void append(trajectory::Trajectory& into, const trajectory::Trajectory& segment) {
  if (into.points.empty()) {
    into = segment;
    return;
  }
  const double shift = into.points.back().time - segment.points.front().time;
  for (std::size_t i = 1; i < segment.points.size(); ++i) {
    trajectory::TrajectoryPoint p = segment.points[i];
    p.time += shift;
    into.points.push_back(p);
  }
}

trajectory::Trajectory table26(const Supervisor& checker) {
  const kinematics::FiveBar& five_bar = checker.controller().model().kinematics();
  std::ifstream file(std::string(FIVEBAR_SOURCE_DIR) + "/tests/data/table26_move.csv");
  if (!file) throw std::runtime_error("cannot read tests/data/table26_move.csv");
  trajectory::Trajectory out;
  std::optional<Joints> current;
  std::string line;
  while (std::getline(file, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto f = split(line);
    if (f[0] == "pause") {
      append(out, pause(*current, std::stod(f[4])));
      continue;
    }
    Joints target;
    if (f[0] == "via") {
      target = Joints(std::stod(f[1]), std::stod(f[2])) * kDeg;
    } else {
      const Vec2 c(std::stod(f[1]) / 1000.0, std::stod(f[2]) / 1000.0);
      const auto ik = five_bar.inverse(c, *model::parse_working_mode(f[3]));
      if (!ik) throw std::runtime_error("table 26: unreachable point " + line);
      target = current ? unwrapped_goal(five_bar, *current, *ik) : *ik;
    }
    if (current) append(out, checked_segment(checker, *current, target));
    current = target;
  }
  return out;
}

std::array<EncoderConfig, 2> encoders_of(const sim::PlantOptions& options) {
  return {EncoderConfig{options.counts_per_turn, options.counter_bits, options.counter_offset[0]},
          EncoderConfig{options.counts_per_turn, options.counter_bits, options.counter_offset[1]}};
}

RunResult run(sim::Plant& plant, Supervisor& supervisor, double seconds, bool heartbeat,
              const std::function<bool(const StepOutput&)>& each) {
  RunResult result;
  const auto steps = static_cast<std::int64_t>(std::llround(seconds / kPeriod));
  for (std::int64_t k = 0; k < steps; ++k) {
    const sim::EncoderReading reading = plant.read_encoders();
    if (heartbeat) supervisor.heartbeat(reading.time);
    result.last = supervisor.step(reading.time, reading.counts);
    if (result.last.drives_enabled) {
      plant.enable();
      ++result.torque_steps;
    } else {
      plant.disable();
    }
    plant.write_torque(result.last.torque);
    if (result.last.state == SupervisorState::Executing ||
        result.last.state == SupervisorState::Holding) {
      result.max_error = result.max_error.cwiseMax(result.last.error.cwiseAbs());
    }
    const bool more = !each || each(result.last);
    if (plant.advance(kPeriod) != sim::PlantStatus::Ok || !more) break;
  }
  return result;
}

}  // namespace fivebar::control::testing
