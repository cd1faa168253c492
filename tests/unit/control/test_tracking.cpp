// The thesis table-26 move (7.3.3) on the simulated DexTAR: all four working modes and the
// restricted band, tracked by the computed-torque PID with lambda = 60.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "control_support.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;

namespace {

/// The controller's friction estimate in the mismatch test (the plant's viscous friction 20 %
/// low, no Coulomb compensation); the move is built with it so that its torques stay in limits.
ControllerOptions identified_friction() {
  ControllerOptions options;
  options.friction.viscous = Vec2(0.04, 0.04);
  return options;
}

/// The move, built and checked once for all tests.
const Trajectory& move() {
  static const Trajectory trajectory = [] {
    const Supervisor checker(DynamicModel(fivebar::model::dextar()), identified_friction(),
                             SupervisorConfig{}, encoders_of(PlantOptions{}));
    return table26(checker);
  }();
  return trajectory;
}

/// Executes the move on `plant` with a supervisor on `identified`; max tracking error [rad].
Vec2 track(const PlantOptions& options, const DynamicModel& identified,
           const ControllerOptions& controller) {
  const Trajectory& trajectory = move();
  Plant plant(fivebar::model::dextar(), options, trajectory.points.front().position);
  Supervisor supervisor(identified, controller, SupervisorConfig{}, encoders_of(options));
  run(plant, supervisor, kPeriod);
  PreparedTrajectory prepared;
  const CheckResult checked =
      supervisor.prepare(trajectory, supervisor.position(), false, prepared);
  EXPECT_TRUE(checked.ok()) << checked.message();
  EXPECT_TRUE(supervisor.execute(prepared, plant.time()).ok());
  const auto result = run(plant, supervisor, trajectory.duration() + 0.1);
  EXPECT_EQ(result.last.state, SupervisorState::Holding);
  EXPECT_EQ(result.last.fault, Fault::None);
  EXPECT_LT((plant.position() - trajectory.points.back().position).cwiseAbs().maxCoeff(),
            0.7 * kDeg);
  return result.max_error;
}

TEST(Table26, VisitsAllFourModesAndTheRestrictedBand) {
  const DynamicModel model(fivebar::model::dextar());
  const auto& five_bar = model.kinematics();
  std::array<bool, 4> modes{};
  bool restricted = false;
  for (const TrajectoryPoint& s : move().points) {
    const auto mode = five_bar.working_mode(s.position);
    ASSERT_TRUE(mode.has_value());
    if (std::abs(*five_bar.type1_measure(s.position, 0)) > 0.05 &&
        std::abs(*five_bar.type1_measure(s.position, 1)) > 0.05) {
      modes[static_cast<std::size_t>(*mode)] = true;
    }
    restricted = restricted || five_bar.interference(s.position).state ==
                                   fivebar::kinematics::CellState::Restricted;
  }
  EXPECT_EQ(modes, (std::array<bool, 4>{true, true, true, true}));
  EXPECT_TRUE(restricted);
  std::printf("table 26 move: %.3f s, %zu samples\n", move().duration(), move().points.size());
  EXPECT_GT(move().duration(), 3.0);
  // Back at (0, 330) mm at the end.
  const auto end = five_bar.direct(move().points.back().position);
  EXPECT_LT((*end - Vec2(0.0, 0.330)).norm(), 1e-9);
}

TEST(Table26, PerfectModelTracksWithinAHundredthOfADegree) {
  PlantOptions plant;
  plant.counts_per_turn = std::int64_t{1} << 24;
  const Vec2 error = track(plant, DynamicModel(fivebar::model::dextar()), ControllerOptions{});
  RecordProperty("max_error_q1_deg", std::to_string(error[0] / kDeg));
  RecordProperty("max_error_q3_deg", std::to_string(error[1] / kDeg));
  std::printf("perfect model: max tracking error %.5f %.5f deg\n", error[0] / kDeg,
              error[1] / kDeg);
  EXPECT_LT(error.maxCoeff(), 0.01 * kDeg);
}

TEST(Table26, MismatchFrictionAndQuantizationStayUnderThesisFigure) {
  PlantOptions plant;
  plant.mass_scale = 1.1;
  plant.inertia_scale = 1.1;
  plant.friction.viscous = Vec2(0.05, 0.05);
  plant.friction.coulomb = Vec2(0.3, 0.3);
  plant.counts_per_turn = std::int64_t{1} << 17;
  plant.encoder_noise = 0.5;
  plant.seed = 7;
  const Vec2 error = track(plant, DynamicModel(fivebar::model::dextar()), identified_friction());
  RecordProperty("max_error_q1_deg", std::to_string(error[0] / kDeg));
  RecordProperty("max_error_q3_deg", std::to_string(error[1] / kDeg));
  std::printf("mismatched plant: max tracking error %.4f %.4f deg\n", error[0] / kDeg,
              error[1] / kDeg);
  EXPECT_LT(error.maxCoeff(), 0.7 * kDeg);
}

}  // namespace
