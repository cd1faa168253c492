#pragma once

#include <cstddef>
#include <string>

// Caps on the size of a trajectory, whoever makes or runs it: the contract's limits
// (idl/fivebar/limits.idl, idl/README.md "Limits"; libs/wire checks that the two agree).
namespace fivebar::trajectory {

/// Longest motion a planner returns [s]: DexTAR's moves last 0.2 to 0.9 s, and a 120 s motion is
/// slower than anything a lab would watch (a joint crossing the whole multi-turn range at 0.16
/// rad/s).
inline constexpr double kMaxPlanDuration = 120.0;
/// Most samples of a plan reply or of an EXECUTE: 120 s at the controller period of 1 ms (8.6 MB on
/// the wire at 72 bytes a sample).
inline constexpr std::size_t kMaxTrajectoryPoints = 120'001;

/// Samples of a motion of `duration` [s] sampled every `period` [s], both ends included.
std::size_t sample_count(double duration, double period);

/// Empty when a motion of `duration` [s] sampled every `period` [s] keeps within the caps;
/// otherwise `subject`, the duration and the cap it breaks ("the motion lasts 8286 s: above the cap
/// of 120 s (MAX_PLAN_DURATION)").
std::string size_problem(double duration, double period, const std::string& subject);

/// Empty when `count` samples keep within kMaxTrajectoryPoints; otherwise the count and the cap.
std::string count_problem(std::size_t count);

}  // namespace fivebar::trajectory
