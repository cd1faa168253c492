#include <gtest/gtest.h>

#include <cmath>

#include "fivebar/trajectory/straight_line.hpp"
#include "fivebar/trajectory/trajectory.hpp"
#include "fivebar/trajectory/validator.hpp"

namespace fivebar::trajectory {
namespace {

using kinematics::Vec2;
using model::WorkingMode;

/// DexTAR, its map, and a short free straight line between two "-+" configurations.
class ValidatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new model::RobotModel(model::dextar());
    dynamics_ = new dynamics::DynamicModel(*robot_);
    map_ = new workspace::JointMap(workspace::JointMap::build(dynamics_->kinematics()));
    checker_ = new MotionChecker(dynamics_->kinematics(), {},
                                 std::make_shared<const workspace::JointMap>(*map_));
  }
  static void TearDownTestSuite() {
    delete checker_;
    delete map_;
    delete dynamics_;
    delete robot_;
  }

  Joints ik(double x, double y, WorkingMode mode = WorkingMode::MinusPlus) const {
    return *dynamics_->kinematics().inverse(Vec2(x, y), mode);
  }

  ValidationOptions options(bool dynamic_acceleration = false) const {
    ValidationOptions o;
    o.limits = robot_->planning;
    o.restricted = robot_->restricted;
    o.dynamic_acceleration = dynamic_acceleration;
    return o;
  }

  Trajectory line(const Joints& a, const Joints& b, const model::ConstraintSet& set,
                  StraightLine::Shape shape = StraightLine::Shape::Trapezoid) const {
    const StraightLine motion(
        a, b, {set.max_velocity, set.max_acceleration_kinematic, set.max_jerk}, shape);
    SampleResult sampled = sample(motion, Method::StraightLine, 1e-3, *dynamics_);
    EXPECT_TRUE(sampled.ok) << sampled.message;
    return sampled.trajectory;
  }

  static model::RobotModel* robot_;
  static dynamics::DynamicModel* dynamics_;
  static workspace::JointMap* map_;
  static MotionChecker* checker_;
};

model::RobotModel* ValidatorTest::robot_ = nullptr;
dynamics::DynamicModel* ValidatorTest::dynamics_ = nullptr;
workspace::JointMap* ValidatorTest::map_ = nullptr;
MotionChecker* ValidatorTest::checker_ = nullptr;

TEST_F(ValidatorTest, SampledStraightLineIsValidAndTouchesItsLimit) {
  const Joints a = ik(-0.05, 0.30);
  const Joints b = ik(0.06, 0.34);
  const Trajectory trajectory = line(a, b, robot_->planning);
  ASSERT_GT(trajectory.points.size(), 10u);
  EXPECT_EQ(trajectory.points.front().time, 0.0);
  EXPECT_NEAR(trajectory.duration(),
              StraightLine(a, b, {52, 220, 60000}, StraightLine::Shape::Trapezoid).duration(),
              1e-12);
  ValidationOptions o = options();
  o.start = a;
  o.goal_tool = Vec2(0.06, 0.34);
  const ValidationReport report = validate_trajectory(trajectory, *dynamics_, *checker_, o);
  EXPECT_TRUE(report.ok()) << report.message;
  EXPECT_FALSE(report.enters_restricted);
  EXPECT_NEAR(std::max(report.peak_velocity_ratio, report.peak_acceleration_ratio), 1.0, 1e-9);
  EXPECT_GT(report.peak_torque_ratio, 0.0);
  // The samples' effort is the dynamic model's torque.
  const auto& p = trajectory.points[trajectory.points.size() / 3];
  const auto torque = dynamics_->inverse(p.position, p.velocity, p.acceleration);
  EXPECT_LT((torque.value - p.effort).norm(), 1e-12);
}

TEST_F(ValidatorTest, EachBrokenRuleIsNamed) {
  const Joints a = ik(-0.05, 0.30);
  const Joints b = ik(0.06, 0.34);
  const Trajectory good = line(a, b, robot_->planning);
  const std::size_t middle = good.points.size() / 2;
  struct Case {
    const char* name;
    Violation expected;
    std::function<void(Trajectory&, ValidationOptions&)> edit;
  };
  const std::vector<Case> cases{
      {"empty", Violation::TooShort, [](Trajectory& t, ValidationOptions&) { t.points.clear(); }},
      {"nan", Violation::NotFinite,
       [&](Trajectory& t, ValidationOptions&) { t.points[middle].position[0] = std::nan(""); }},
      {"time", Violation::TimeNotIncreasing,
       [&](Trajectory& t, ValidationOptions&) {
         t.points[middle].time = t.points[middle - 1].time;
       }},
      {"start", Violation::StartMismatch,
       [&](Trajectory&, ValidationOptions& o) { o.start = a + Joints(0.01, 0.0); }},
      {"goal", Violation::GoalMismatch,
       [&](Trajectory&, ValidationOptions& o) { o.goal_tool = Vec2(0.07, 0.34); }},
      {"not_at_rest", Violation::NotAtRest,
       [&](Trajectory& t, ValidationOptions& o) {
         t.points.resize(middle);
         o.goal_tool.reset();
       }},
      {"velocity", Violation::Velocity,
       [&](Trajectory&, ValidationOptions& o) { o.limits.max_velocity.setConstant(1.0); }},
      {"acceleration", Violation::Acceleration,
       [&](Trajectory& t, ValidationOptions&) { t.points[middle].acceleration[1] = 300.0; }},
      {"torque", Violation::Torque,
       [&](Trajectory&, ValidationOptions& o) { o.limits.max_torque.setConstant(1e-3); }},
      {"effort", Violation::EffortMismatch,
       [&](Trajectory& t, ValidationOptions&) { t.points[middle].effort[0] += 0.5; }},
      {"continuity", Violation::Discontinuous,
       [&](Trajectory& t, ValidationOptions&) { t.points[middle].position[1] += 0.01; }},
  };
  for (const auto& c : cases) {
    Trajectory t = good;
    ValidationOptions o = options();
    o.start = a;
    o.goal_tool = Vec2(0.06, 0.34);
    c.edit(t, o);
    const ValidationReport report = validate_trajectory(t, *dynamics_, *checker_, o);
    EXPECT_EQ(report.where.reason, c.expected) << c.name << ": " << report.message;
    EXPECT_FALSE(report.message.empty()) << c.name;
  }
}

// Issue 21: a broken limit says where, in the motion checker's terms: the sample, the joint, the
// value and the limit it broke.
TEST_F(ValidatorTest, ABrokenLimitNamesItsSampleJointValueAndLimit) {
  const Joints a = ik(-0.05, 0.30);
  const Joints b = ik(0.06, 0.34);
  Trajectory t = line(a, b, robot_->planning);
  const std::size_t middle = t.points.size() / 2;
  t.points[middle].acceleration[1] = 300.0;
  ValidationOptions o = options();
  const ValidationReport report = validate_trajectory(t, *dynamics_, *checker_, o);
  ASSERT_EQ(report.where.reason, Violation::Acceleration) << report.message;
  EXPECT_EQ(report.where.reason, Violation::Acceleration);
  EXPECT_EQ(report.where.sample, middle);
  EXPECT_EQ(report.where.joint, 1);
  EXPECT_EQ(report.where.value, 300.0);
  EXPECT_EQ(report.where.limit, robot_->planning.max_acceleration_kinematic);
  EXPECT_EQ(report.time, t.points[middle].time);

  o.limits.max_velocity.setConstant(1.0);
  const ValidationReport fast =
      validate_trajectory(line(a, b, robot_->planning), *dynamics_, *checker_, o);
  ASSERT_EQ(fast.where.reason, Violation::Velocity) << fast.message;
  EXPECT_GT(fast.where.sample, 0u);
  EXPECT_GE(fast.where.joint, 0);
  EXPECT_GT(fast.where.value, 1.0);
  EXPECT_EQ(fast.where.limit, 1.0);
}

TEST_F(ValidatorTest, InterferenceBetweenSamplesIsCaught) {
  // A full turn of motor 1 at q3 = 82 deg sweeps through the disassembled region.
  const Joints a = ik(-0.05, 0.30);
  const Joints b = a - Joints(2.0 * M_PI, 0.0);
  // The dynamics are undefined where the chain comes apart: sample the kinematics alone.
  const StraightLine motion(a, b, {52.0, 220.0, 60000.0}, StraightLine::Shape::Trapezoid);
  Trajectory trajectory;
  for (double t = 0.0; t < motion.duration(); t += 1e-3) {
    const JointState s = motion.at(t);
    trajectory.points.push_back({t, s.position, s.velocity, s.acceleration, Joints::Zero()});
  }
  trajectory.points.push_back(
      {motion.duration(), b, Joints::Zero(), Joints::Zero(), Joints::Zero()});
  ValidationOptions o = options();
  o.allow_restricted = true;
  ValidationReport report = validate_trajectory(trajectory, *dynamics_, *checker_, o);
  EXPECT_EQ(report.where.reason, Violation::Interference) << report.message;

  // Two samples only: the check between them must still find the blocked cells.
  Trajectory sparse = trajectory;
  sparse.points = {trajectory.points.front(), trajectory.points.back()};
  report = validate_trajectory(sparse, *dynamics_, *checker_, o);
  EXPECT_EQ(report.where.reason, Violation::Interference) << report.message;
}

TEST_F(ValidatorTest, ObstacleBlocks) {
  const Joints a = ik(-0.05, 0.30);
  const Joints b = ik(0.06, 0.34);
  const Trajectory trajectory = line(a, b, robot_->planning);
  workspace::ObstacleSet obstacles;
  workspace::Obstacle disc;
  disc.shape = workspace::Circle{Vec2(0.005, 0.32), 0.01};
  obstacles.obstacles.push_back(disc);
  const MotionChecker with_obstacle(dynamics_->kinematics(), obstacles);
  const ValidationReport report =
      validate_trajectory(trajectory, *dynamics_, with_obstacle, options());
  EXPECT_EQ(report.where.reason, Violation::Interference) << report.message;
  EXPECT_NE(report.message.find("obstacle"), std::string::npos) << report.message;
}

TEST_F(ValidatorTest, RestrictedBandNeedsPermissionAndTheRestrictedLimits) {
  // Find a "-+" point whose distal angle lies in (145, 162] degrees: the restricted band.
  std::optional<Joints> inside;
  for (double y = 0.30; y > 0.05 && !inside; y -= 0.001) {
    const Joints q = ik(0.0, y);
    if (dynamics_->kinematics().interference(q).state == kinematics::CellState::Restricted &&
        map_->cell_at(q).state == kinematics::CellState::Restricted) {
      inside = q;
    }
  }
  ASSERT_TRUE(inside);
  const Joints outside = ik(0.0, 0.33);
  ValidationOptions o = options();
  EXPECT_EQ(validate_trajectory(line(outside, *inside, robot_->planning), *dynamics_, *checker_, o)
                .where.reason,
            Violation::Restricted);
  o.allow_restricted = true;
  // Fast (planning limits) inside the band: the restricted set applies and is broken.
  const ValidationReport fast =
      validate_trajectory(line(outside, *inside, robot_->planning), *dynamics_, *checker_, o);
  EXPECT_TRUE(fast.enters_restricted);
  EXPECT_EQ(fast.where.reason, Violation::Acceleration) << fast.message;
  // Timed within the restricted set (and slowly enough for its 1 N m), it is valid.
  model::ConstraintSet gentle = robot_->restricted;
  gentle.max_velocity = 2.0;
  gentle.max_acceleration_kinematic = 5.0;
  const ValidationReport slow =
      validate_trajectory(line(outside, *inside, gentle), *dynamics_, *checker_, o);
  EXPECT_TRUE(slow.ok()) << to_string(slow.where.reason) << ": " << slow.message;
  EXPECT_TRUE(slow.enters_restricted);
}

// Issue 24: each joint against its own limit. On a line where one motor moves faster than the
// other, a limit between their peaks refuses the trajectory on the fast motor only.
TEST_F(ValidatorTest, EachJointIsHeldToItsOwnVelocityLimit) {
  const Joints a = ik(-0.05, 0.30);
  const Joints b = ik(0.06, 0.34);
  const Trajectory t = line(a, b, robot_->planning);
  Eigen::Vector2d peak = Eigen::Vector2d::Zero();  // [rad/s]
  for (const TrajectoryPoint& p : t.points) peak = peak.cwiseMax(p.velocity.cwiseAbs());
  const int fast = peak[0] > peak[1] ? 0 : 1;
  const int slow = 1 - fast;
  ASSERT_GT(peak[fast], 1.2 * peak[slow]);
  const double between = 0.5 * (peak[0] + peak[1]);
  ValidationOptions o = options();
  o.limits.max_velocity[slow] = between;
  EXPECT_TRUE(validate_trajectory(t, *dynamics_, *checker_, o).ok());
  o.limits.max_velocity[slow] = robot_->planning.max_velocity;
  o.limits.max_velocity[fast] = between;
  const ValidationReport report = validate_trajectory(t, *dynamics_, *checker_, o);
  ASSERT_EQ(report.where.reason, Violation::Velocity) << report.message;
  EXPECT_EQ(report.where.joint, fast);
  EXPECT_EQ(report.where.limit, between);
  EXPECT_GT(report.where.value, between);
}

TEST_F(ValidatorTest, JerkCheckedOnlyWhenAsked) {
  const Joints a = ik(-0.05, 0.30);
  const Joints b = ik(0.06, 0.34);
  ValidationOptions o = options();
  o.check_jerk = true;
  // The trapezoid's acceleration steps: infinite jerk.
  EXPECT_EQ(
      validate_trajectory(line(a, b, robot_->planning), *dynamics_, *checker_, o).where.reason,
      Violation::Jerk);
  const auto smooth = line(a, b, robot_->planning, StraightLine::Shape::Smoothed);
  const ValidationReport report = validate_trajectory(smooth, *dynamics_, *checker_, o);
  EXPECT_TRUE(report.ok()) << report.message;
}

TEST_F(ValidatorTest, BadOptionsThrow) {
  ValidationOptions o = options();
  o.limits.max_torque[1] = -1.0;
  EXPECT_THROW(validate_trajectory(Trajectory{}, *dynamics_, *checker_, o), std::invalid_argument);
}

TEST(Method, NamesRoundTrip) {
  for (const Method m :
       {Method::TimeOptimal, Method::RandomSplines, Method::RandomSplinesFixed, Method::NlpFixed,
        Method::StraightLine, Method::StraightLineSmooth, Method::CartesianPath}) {
    EXPECT_EQ(parse_method(to_string(m)), m);
  }
  EXPECT_FALSE(parse_method("fastest"));
}

}  // namespace
}  // namespace fivebar::trajectory
