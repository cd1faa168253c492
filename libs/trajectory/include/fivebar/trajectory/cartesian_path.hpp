#pragma once

#include <string>
#include <vector>

#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/trajectory/nlp_timing.hpp"

namespace fivebar::trajectory {

using kinematics::Vec2;

/// `segments` + 1 points equally spaced on a circle [m], counter-clockwise from `start_angle`
/// [rad]; the last point is the first again (a closed loop). Throws std::invalid_argument for
/// fewer than 3 segments, a radius that is not positive or a non-finite argument.
std::vector<Vec2> circle_points(const Vec2& centre, double radius, int segments,
                                double start_angle = 0.0);

/// `count` points equally spaced by arc length along a polyline [m], both ends included.
/// Throws std::invalid_argument for fewer than 2 vertices or points, a non-finite vertex or a
/// polyline of zero length.
std::vector<Vec2> polyline_points(const std::vector<Vec2>& vertices, int count);

/// The joint waypoints of a Cartesian path in one working mode.
struct CartesianWaypoints {
  TimingStatus status = TimingStatus::InvalidRequest;
  std::string message;
  std::vector<Joints> waypoints;  ///< IK of every point in the mode, unwrapped [rad]

  bool ok() const { return status == TimingStatus::Ok; }
};

/// Inverse kinematics of every point in `mode` (no mode change; every point must be free of
/// interference in that mode, with the positive assembly mode), each solution on the turn
/// closest to the previous one. Never throws: bad input gives InvalidRequest, a point that the
/// mode cannot reach (or not free of interference) gives Unreachable with its index.
CartesianWaypoints cartesian_waypoints(const kinematics::FiveBar& five_bar,
                                       const std::vector<Vec2>& points, model::WorkingMode mode);

/// A Cartesian path followed in one working mode, timed two ways (thesis 7.2.6).
struct CartesianPathResult {
  TimingStatus status = TimingStatus::InvalidRequest;
  std::string message;
  std::vector<Joints> waypoints;       ///< IK of every point in the mode, unwrapped [rad]
  TimingResult equal_steps;            ///< equal time steps between the points
  TimingResult nlp;                    ///< durations optimized by time_fixed_path
  double equal_steps_deviation = 0.0;  ///< largest distance of the tool from the polyline [m]
  double nlp_deviation = 0.0;          ///< the same for the NLP timing [m]
};

/// cartesian_waypoints(), then the spline through those joint waypoints timed with equal steps
/// and with the NLP. Never throws; the status and message are those of cartesian_waypoints()
/// when it fails.
CartesianPathResult follow_cartesian_path(const kinematics::FiveBar& five_bar,
                                          const std::vector<Vec2>& points, model::WorkingMode mode,
                                          const JointLimits& limits,
                                          const NlpOptions& options = {});

/// Largest distance [m] between the tool, sampled densely along the motion, and the polyline
/// through `points`: how far the timed spline strays from the Cartesian path.
double path_deviation(const kinematics::FiveBar& five_bar, const Motion& motion,
                      const std::vector<Vec2>& points);

}  // namespace fivebar::trajectory
