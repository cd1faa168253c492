#pragma once

#include <gtest/gtest.h>

#include <cmath>

#include "fivebar/trajectory/trajectory_planner.hpp"
#include "fivebar/trajectory/validator.hpp"

namespace fivebar::trajectory {

/// Re-checks a returned trajectory independently of the planner's own validation: at rest at
/// both ends, at the goal [m] in the goal mode it reports, and accepted by the validator with the
/// robot's own planning set (the interference map checked densely between samples).
inline void expect_sound(const PlanOutcome& outcome, const TrajectoryPlanner& planner,
                         const Vec2& goal) {
  ASSERT_EQ(outcome.status, PlanStatus::Ok) << outcome.message;
  const auto& points = outcome.trajectory.points;
  ASSERT_GE(points.size(), 2u);
  EXPECT_LT(points.front().velocity.norm(), 1e-9);
  EXPECT_LT(points.back().velocity.norm(), 1e-9);
  const auto tool = planner.dynamics().kinematics().direct(points.back().position);
  ASSERT_TRUE(tool);
  EXPECT_LT((*tool - goal).norm(), 1e-6);
  EXPECT_NEAR(outcome.trajectory.duration(), points.back().time, 0.0);
  EXPECT_EQ(*planner.dynamics().kinematics().working_mode(points.back().position),
            outcome.goal_mode);
  ValidationOptions options;
  options.limits = planner.dynamics().robot().planning;
  options.restricted = planner.dynamics().robot().restricted;
  options.dynamic_acceleration = uses_dynamic_model(outcome.method);
  options.allow_restricted = outcome.validation.enters_restricted;
  const ValidationReport report = validate_trajectory(outcome.trajectory, planner.dynamics(),
                                                      planner.paths().checker(), options);
  EXPECT_TRUE(report.ok()) << report.message;
}

/// The thesis's 150 mm circle (7.2.6) as a Cartesian path query in "-+", from its first point:
/// centre (-0.23, -0.07) m, 24 segments.
inline PlanQuery circle_query() {
  PlanQuery query;
  const Vec2 centre(-0.23, -0.07);
  for (int k = 0; k <= 24; ++k) {
    const double angle = 2.0 * M_PI * k / 24;
    query.cartesian_path.push_back(centre + 0.075 * Vec2(std::cos(angle), std::sin(angle)));
  }
  query.start_tool = query.cartesian_path.front();
  query.start_mode = WorkingMode::MinusPlus;
  return query;
}

}  // namespace fivebar::trajectory
