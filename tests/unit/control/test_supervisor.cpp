#include <gtest/gtest.h>

#include <cmath>

#include "control_support.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;

namespace {

const Joints kAway = kHome + Joints(0.5, 0.5);  // a free configuration nearby, -+
/// Kinematic acceleration of the test moves: within the 22 N m of the robot set [rad/s^2].
constexpr double kAcceleration = 150.0;

/// A nominal plant at q0 and a supervisor on the nominal model, with the default settings.
struct Rig {
  DynamicModel model{fivebar::model::dextar()};
  PlantOptions plant_options;
  Plant plant;
  Supervisor supervisor;

  explicit Rig(const Joints& q0 = kHome, SupervisorConfig config = {})
      : plant(fivebar::model::dextar(), plant_options, q0),
        supervisor(model, ControllerOptions{}, config, encoders_of(plant_options)) {
    run(plant, supervisor, kPeriod);  // one idle step: the position is known
  }

  CheckResult start(const Trajectory& trajectory, bool loop = false) {
    PreparedTrajectory prepared;
    const CheckResult checked =
        supervisor.prepare(trajectory, supervisor.position(), loop, prepared);
    if (!checked.ok()) return checked;
    return supervisor.execute(prepared, plant.time());
  }
};

Trajectory out_and_back(const DynamicModel& model, double acceleration = kAcceleration) {
  Trajectory t = straight(kHome, kAway, acceleration, model);
  append(t, straight(kAway, kHome, acceleration, model));
  return t;
}

TEST(Supervisor, AcceptsAValidTrajectoryAndEndsHolding) {
  Rig rig;
  const Trajectory t = straight(kHome, kAway, kAcceleration, rig.model);
  ASSERT_TRUE(rig.start(t).ok());
  EXPECT_EQ(rig.supervisor.state(), SupervisorState::Executing);
  const auto result = run(rig.plant, rig.supervisor, t.duration() + 0.3);
  EXPECT_EQ(result.last.state, SupervisorState::Holding);
  EXPECT_EQ(result.last.desired.position, kAway);
  EXPECT_LT((rig.plant.position() - kAway).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(rig.plant.velocity().norm(), 1e-2);
  // Holding can be released; the drives go off.
  EXPECT_TRUE(rig.supervisor.reset());
  EXPECT_FALSE(run(rig.plant, rig.supervisor, kPeriod).last.drives_enabled);
}

/// Expects `trajectory` rejected with `reason`, and no torque on the plant afterwards.
void expect_rejected(Rig& rig, const Trajectory& trajectory, Violation reason,
                     const Joints& current = kHome, bool loop = false) {
  PreparedTrajectory prepared;
  const CheckResult result = rig.supervisor.prepare(trajectory, current, loop, prepared);
  EXPECT_EQ(result.reason, reason) << result.message();
  EXPECT_FALSE(result.message().empty());
  EXPECT_TRUE(prepared.trajectory.points.empty());
  const Joints before = rig.plant.position();
  const auto after = run(rig.plant, rig.supervisor, 0.05);
  EXPECT_EQ(after.torque_steps, 0);
  EXPECT_EQ(after.last.state, SupervisorState::Idle);
  EXPECT_EQ(rig.plant.position(), before);
}

TEST(Supervisor, RejectsUnsafeTrajectoriesBeforeAnyTorque) {
  Rig rig;
  const Trajectory good = straight(kHome, kAway, kAcceleration, rig.model);
  const std::size_t mid = good.points.size() / 2;
  {
    Trajectory t = good;
    t.points[mid].velocity += Vec2(5.0, 0.0);  // velocity jump of 5 rad/s in 1 ms
    expect_rejected(rig, t, Violation::Discontinuous);
  }
  {
    Trajectory t = good;
    t.points[mid].position += Vec2(0.0, 0.01);  // position jump
    expect_rejected(rig, t, Violation::Discontinuous);
  }
  expect_rejected(rig, good, Violation::StartMismatch, kHome + Joints(0.2, 0.0));
  {
    // (0, 330) -+ to (85, -180) -+ in a straight joint-space line meets interferences, and
    // disassembled configurations where the model has no torque: a planner cannot sample it, so
    // it is sampled here with zero effort, as a faulty planner might send it.
    const fivebar::kinematics::FiveBar& five_bar = rig.model.kinematics();
    const Joints goal =
        *five_bar.inverse(Vec2(0.085, -0.180), fivebar::model::WorkingMode::MinusPlus);
    const auto& set = rig.model.robot().robot;
    const fivebar::trajectory::StraightLine line(
        kHome, goal, {set.max_velocity, 240.0, set.max_jerk},
        fivebar::trajectory::StraightLine::Shape::Smoothed);
    const auto method = fivebar::trajectory::Method::StraightLineSmooth;
    EXPECT_FALSE(fivebar::trajectory::sample(line, method, kPeriod, rig.model).ok);
    Trajectory t{method, {}};
    const auto steps = static_cast<int>(std::ceil(line.duration() / kPeriod));
    for (int k = 0; k <= steps; ++k) {
      const double time = k == steps ? line.duration() : k * kPeriod;
      const auto state = line.at(time);
      t.points.push_back({time, state.position, state.velocity, state.acceleration, Vec2::Zero()});
    }
    expect_rejected(rig, t, Violation::Interference);
  }
  // 1000 rad/s^2 is within the acceleration limit, but the torque it takes is not.
  expect_rejected(rig, straight(kHome, kAway, 1000.0, rig.model), Violation::Torque);
  {
    Trajectory t = good;
    t.points[mid].effort[1] = 30.0;  // the planner's effort above 22 N m
    expect_rejected(rig, t, Violation::Torque);
  }
  {
    Trajectory t = good;
    t.points[mid].acceleration[0] = std::nan("");
    expect_rejected(rig, t, Violation::NotFinite);
  }
  {
    Trajectory t = good;
    t.points[mid].velocity[0] = 60.0;
    expect_rejected(rig, t, Violation::Velocity);
  }
  {
    Trajectory t = good;
    t.points[mid].time = t.points[mid - 1].time;
    expect_rejected(rig, t, Violation::TimeNotIncreasing);
  }
  {
    Trajectory t = good;
    t.points.resize(mid);  // ends moving
    expect_rejected(rig, t, Violation::NotAtRest);
  }
  expect_rejected(rig, Trajectory{good.method, {good.points[0]}}, Violation::TooShort);
  expect_rejected(rig, good, Violation::LoopNotClosed, kHome, true);
}

// Found by tests/fuzz/execution_command_cdr: the dense interference check between two samples
// ran one verdict per 0.0087 rad of their distance before any limit was checked, so a jump of
// 1e9 rad took ~1e11 verdicts and one of 1.48e216 rad overflowed the count (undefined behaviour).
TEST(Supervisor, JumpsFartherThanTheLimitsAllowAreRefusedBeforeTheDenseInterferenceCheck) {
  Rig rig;
  const Trajectory good = straight(kHome, kAway, kAcceleration, rig.model);
  for (const double jump : {1e9, 1.48417e216}) {
    Trajectory t = good;
    t.points[t.points.size() / 2].position[0] += jump;
    expect_rejected(rig, t, Violation::Discontinuous);
  }
  // As far in a time the limits would allow it: 1e300 s later, at rest 1e216 rad away.
  Trajectory far = good;
  far.points.push_back(far.points.back());
  far.points.back().time += 1e300;
  far.points.back().position[0] += 1.48417e216;
  expect_rejected(rig, far, Violation::Discontinuous);
}

TEST(Supervisor, AppliesTheMultiTurnOffset) {
  const Joints turns(2.0 * std::numbers::pi, -4.0 * std::numbers::pi);
  Rig rig(kHome + turns);
  EXPECT_LT((rig.supervisor.position() - (kHome + turns)).cwiseAbs().maxCoeff(), 1e-4);
  const Trajectory t = straight(kHome, kAway, kAcceleration, rig.model);
  PreparedTrajectory prepared;
  ASSERT_TRUE(rig.supervisor.prepare(t, rig.supervisor.position(), false, prepared).ok());
  EXPECT_LT((prepared.offset - turns).norm(), 1e-12);
  EXPECT_EQ(prepared.trajectory.points.back().position, kAway + prepared.offset);
  ASSERT_TRUE(rig.supervisor.execute(prepared, rig.plant.time()).ok());
  run(rig.plant, rig.supervisor, t.duration() + 0.2);
  EXPECT_LT((rig.plant.position() - (kAway + turns)).cwiseAbs().maxCoeff(), 1e-4);
}

// Issue 18: a trajectory starting at -1 s or +1 s was accepted (and shifted to 0). Times start at
// 0.
TEST(Supervisor, ATrajectoryStartingAtMinusOneSecondIsRefused) {
  Rig rig;
  for (const double start : {-1.0, 1.0, 2.5}) {
    Trajectory t = straight(kHome, kAway, kAcceleration, rig.model);
    for (auto& p : t.points) p.time += start;
    PreparedTrajectory prepared;
    const CheckResult check = rig.supervisor.prepare(t, kHome, false, prepared);
    EXPECT_EQ(check.reason, Violation::TimeNotFromZero) << start;
    EXPECT_EQ(check.sample, 0u);
    EXPECT_EQ(check.value, start);
    EXPECT_NE(check.message().find("the first sample's time is not 0"), std::string::npos)
        << check.message();
  }
}

TEST(Supervisor, RefusesWhileBusyOrWhenTheRobotMoved) {
  Rig rig;
  const Trajectory t = straight(kHome, kAway, kAcceleration, rig.model);
  ASSERT_TRUE(rig.start(t).ok());
  PreparedTrajectory prepared;
  ASSERT_TRUE(rig.supervisor.prepare(t, kHome, false, prepared).ok());
  EXPECT_EQ(rig.supervisor.execute(prepared, rig.plant.time()).reason, Violation::Busy);
  run(rig.plant, rig.supervisor, t.duration() + 0.1);
  // Holding at kAway now: the trajectory prepared from kHome no longer starts at the robot.
  EXPECT_EQ(rig.supervisor.execute(prepared, rig.plant.time()).reason, Violation::StartMismatch);
  EXPECT_EQ(prepared.trajectory.points.size(), t.points.size());
}

TEST(Supervisor, LargeErrorFaultsWithTorqueOffUntilReset) {
  Rig rig;
  const Trajectory t = straight(kHome, kAway, kAcceleration, rig.model);
  ASSERT_TRUE(rig.start(t).ok());
  run(rig.plant, rig.supervisor, 0.05);
  rig.plant.set_disturbance(Vec2(-200.0, 200.0));  // the arm is blocked
  const auto result = run(rig.plant, rig.supervisor, 0.5, true, [](const StepOutput& out) {
    return out.state != SupervisorState::Fault;
  });
  EXPECT_EQ(result.last.state, SupervisorState::Fault);
  EXPECT_EQ(result.last.fault, Fault::TrackingError);
  EXPECT_EQ(result.last.torque, Vec2::Zero());
  EXPECT_FALSE(result.last.drives_enabled);
  EXPECT_GT(result.last.error.cwiseAbs().maxCoeff(), rig.supervisor.config().max_tracking_error);
  rig.plant.set_disturbance(Vec2::Zero());
  const auto faulted = run(rig.plant, rig.supervisor, 0.05);
  EXPECT_EQ(faulted.torque_steps, 0);
  EXPECT_EQ(faulted.last.state, SupervisorState::Fault);
  EXPECT_FALSE(rig.supervisor.stop());
  EXPECT_TRUE(rig.supervisor.reset());
  EXPECT_EQ(rig.supervisor.state(), SupervisorState::Idle);
  EXPECT_EQ(run(rig.plant, rig.supervisor, kPeriod).last.fault, Fault::None);
}

TEST(Supervisor, StopDeceleratesAlongThePathWithinTheLimits) {
  Rig rig;
  const Trajectory t = straight(kHome, kAway, kAcceleration, rig.model);
  ASSERT_TRUE(rig.start(t).ok());
  run(rig.plant, rig.supervisor, 0.4 * t.duration());
  ASSERT_TRUE(rig.supervisor.stop());
  const auto& robot = rig.model.robot();
  double peak_acceleration = 0.0, peak_velocity = 0.0, stop_time = 0.0;
  const auto result = run(rig.plant, rig.supervisor, 1.0, true, [&](const StepOutput& out) {
    if (out.state != SupervisorState::Executing) return false;
    EXPECT_EQ(out.stopping, StopCause::Command);
    peak_acceleration = std::max(peak_acceleration, out.desired.acceleration.cwiseAbs().maxCoeff());
    peak_velocity = std::max(peak_velocity, out.desired.velocity.cwiseAbs().maxCoeff());
    stop_time += kPeriod;
    return true;
  });
  EXPECT_EQ(result.last.state, SupervisorState::Holding);
  EXPECT_LT(result.last.progress, 1.0);
  // The path deceleration adds at most the stop acceleration to the trajectory's own.
  EXPECT_LE(peak_acceleration, kAcceleration + robot.robot.max_acceleration_kinematic + 1.0);
  EXPECT_LE(peak_velocity, robot.robot.max_velocity);
  EXPECT_LT(stop_time, peak_velocity / robot.robot.max_acceleration_kinematic * 1.5 + 0.01);
  run(rig.plant, rig.supervisor, 0.2);
  EXPECT_LT(rig.plant.velocity().norm(), 1e-2);
  // The robot stopped on the path: between the start and the goal of the straight line.
  const Vec2 along = (rig.plant.position() - kHome).cwiseQuotient(kAway - kHome);
  EXPECT_NEAR(along[0], along[1], 1e-3);
  EXPECT_GT(along[0], 0.4);
  EXPECT_LT(along[0], 1.0);
}

TEST(Supervisor, EstopCutsTheTorqueAtOnce) {
  Rig rig;
  const Trajectory t = straight(kHome, kAway, kAcceleration, rig.model);
  ASSERT_TRUE(rig.start(t).ok());
  const auto moving = run(rig.plant, rig.supervisor, 0.1);
  EXPECT_TRUE(moving.last.drives_enabled);
  EXPECT_GT(moving.last.torque.norm(), 0.0);
  rig.supervisor.estop();
  const auto first = run(rig.plant, rig.supervisor, kPeriod);
  EXPECT_EQ(first.last.state, SupervisorState::Estop);
  EXPECT_EQ(first.last.torque, Vec2::Zero());
  EXPECT_FALSE(first.last.drives_enabled);
  EXPECT_EQ(first.torque_steps, 0);
  PreparedTrajectory prepared;
  ASSERT_TRUE(rig.supervisor
                  .prepare(pause(rig.supervisor.position(), 0.1), rig.supervisor.position(), false,
                           prepared)
                  .ok());
  EXPECT_EQ(rig.supervisor.execute(prepared, rig.plant.time()).reason, Violation::Busy);
  EXPECT_TRUE(rig.supervisor.reset());
  EXPECT_EQ(rig.supervisor.state(), SupervisorState::Idle);
}

TEST(Supervisor, WatchdogStopsAnExecutionWithoutHeartbeat) {
  SupervisorConfig config;
  config.watchdog_timeout = 0.1;
  Rig rig(kHome, config);
  const Trajectory t = straight(kHome, kAway, 10.0, rig.model);
  ASSERT_TRUE(rig.start(t).ok());
  double stopped_at = -1.0;
  const auto result =
      run(rig.plant, rig.supervisor, t.duration() + 0.5, false, [&](const StepOutput& out) {
        if (stopped_at < 0.0 && out.stopping == StopCause::Watchdog) {
          stopped_at = rig.plant.time();
        }
        return true;
      });
  EXPECT_NEAR(stopped_at, 0.1 + 2 * kPeriod, 2 * kPeriod);
  EXPECT_EQ(result.last.state, SupervisorState::Holding);
  EXPECT_GT((rig.plant.position() - kAway).cwiseAbs().maxCoeff(), 0.05);
}

TEST(Supervisor, LoopModeRepeatsUntilStopped) {
  Rig rig;
  const Trajectory t = out_and_back(rig.model);
  ASSERT_TRUE(rig.start(t, true).ok());
  const auto looping = run(rig.plant, rig.supervisor, 2.5 * t.duration());
  EXPECT_EQ(looping.last.state, SupervisorState::Executing);
  EXPECT_EQ(looping.last.repetitions, 2);
  EXPECT_LT(looping.max_error.maxCoeff(), 1e-3);
  EXPECT_TRUE(rig.supervisor.stop());
  const auto stopped = run(rig.plant, rig.supervisor, t.duration());
  EXPECT_EQ(stopped.last.state, SupervisorState::Holding);
}

TEST(Supervisor, HoldFromIdleKeepsThePosition) {
  Rig rig;
  EXPECT_TRUE(rig.supervisor.hold());
  rig.plant.set_disturbance(Vec2(0.5, -0.5));
  const auto result = run(rig.plant, rig.supervisor, 0.5);
  EXPECT_EQ(result.last.state, SupervisorState::Holding);
  EXPECT_TRUE(result.last.drives_enabled);
  EXPECT_LT((rig.plant.position() - kHome).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_FALSE(rig.supervisor.hold());
}

TEST(Supervisor, ClockGoingBackFaults) {
  Rig rig;
  EXPECT_TRUE(rig.supervisor.hold());
  const auto counts = rig.plant.read_encoders().counts;
  rig.supervisor.step(1.0, counts);
  const StepOutput out = rig.supervisor.step(0.5, counts);
  EXPECT_EQ(out.state, SupervisorState::Fault);
  EXPECT_EQ(out.fault, Fault::ClockError);
  EXPECT_EQ(out.torque, Vec2::Zero());
}

TEST(Supervisor, RejectsBadConfiguration) {
  const DynamicModel model(fivebar::model::dextar());
  SupervisorConfig config;
  config.max_tracking_error = 0.0;
  EXPECT_THROW(Supervisor(model, ControllerOptions{}, config, encoders_of(PlantOptions{})),
               std::invalid_argument);
  config = SupervisorConfig{};
  config.interference_step = -1.0;
  EXPECT_THROW(Supervisor(model, ControllerOptions{}, config, encoders_of(PlantOptions{})),
               std::invalid_argument);
}

}  // namespace

namespace {

TEST(Supervisor, RestrictedBandLimitsApplyInsideTheBand) {
  Rig rig;
  // (0, 18) mm in the +- mode has a distal angle of 20 deg: inside the restricted band.
  const auto& five_bar = rig.model.kinematics();
  const Joints band = *five_bar.inverse(Vec2(0.0, 0.018), fivebar::model::WorkingMode::PlusMinus);
  ASSERT_EQ(five_bar.interference(band).state, fivebar::kinematics::CellState::Restricted);
  const Joints nearby = band + Joints(0.02, 0.02);
  ASSERT_EQ(five_bar.interference(nearby).state, fivebar::kinematics::CellState::Restricted);
  PreparedTrajectory prepared;
  // 50 rad/s^2 is fine outside the band, above the restricted set's 10 rad/s^2 inside it.
  const CheckResult fast =
      rig.supervisor.prepare(straight(band, nearby, 50.0, rig.model), band, false, prepared);
  EXPECT_EQ(fast.reason, Violation::Acceleration) << fast.message();
  EXPECT_NEAR(fast.limit, 10.0 * (1.0 + rig.supervisor.config().limit_tolerance), 1e-12);
  EXPECT_TRUE(
      rig.supervisor.prepare(straight(band, nearby, 5.0, rig.model), band, false, prepared).ok());
}

TEST(Supervisor, CountsSaturatedSteps) {
  const DynamicModel model(fivebar::model::dextar());
  ControllerOptions weak;
  weak.torque_limit = 3.0;  // the drives clamp below what the move needs
  PlantOptions options;
  Plant plant(fivebar::model::dextar(), options, kHome);
  Supervisor supervisor(model, weak, SupervisorConfig{}, encoders_of(options));
  run(plant, supervisor, kPeriod);
  PreparedTrajectory prepared;
  ASSERT_TRUE(
      supervisor.prepare(straight(kHome, kAway, kAcceleration, model), kHome, false, prepared)
          .ok());
  ASSERT_TRUE(supervisor.execute(prepared, plant.time()).ok());
  const auto result = run(plant, supervisor, 0.05);
  EXPECT_GT(result.last.saturations, 10);
  EXPECT_LE(result.last.torque.cwiseAbs().maxCoeff(), 3.0);
}

}  // namespace

namespace {

TEST(Supervisor, TracksAcrossTheEncoderCounterWrap) {
  const DynamicModel model(fivebar::model::dextar());
  PlantOptions options;
  // q1's counter reads 2^32 - 100 at kHome: moving towards kAway wraps it through zero.
  const auto home_counts = static_cast<std::int64_t>(std::floor(
      kHome[0] * static_cast<double>(options.counts_per_turn) / (2.0 * std::numbers::pi) + 0.5));
  options.counter_offset = {static_cast<std::uint32_t>((std::int64_t{1} << 32) - 100 - home_counts),
                            7u};
  Plant plant(fivebar::model::dextar(), options, kHome);
  Supervisor supervisor(model, ControllerOptions{}, SupervisorConfig{}, encoders_of(options));
  run(plant, supervisor, kPeriod);
  EXPECT_GT(plant.read_encoders().counts[0], 0xFFFFFF00u);
  PreparedTrajectory prepared;
  ASSERT_TRUE(supervisor
                  .prepare(straight(kHome, kAway, kAcceleration, model), supervisor.position(),
                           false, prepared)
                  .ok());
  EXPECT_EQ(prepared.offset, Vec2::Zero());
  ASSERT_TRUE(supervisor.execute(prepared, plant.time()).ok());
  const auto result = run(plant, supervisor, 0.5);
  EXPECT_LT(plant.read_encoders().counts[0], 20000u);  // wrapped
  EXPECT_EQ(result.last.state, SupervisorState::Holding);
  EXPECT_LT(result.max_error.maxCoeff(), 1e-3);
  EXPECT_LT((result.last.q - kAway).cwiseAbs().maxCoeff(), 1e-3);
}

}  // namespace
