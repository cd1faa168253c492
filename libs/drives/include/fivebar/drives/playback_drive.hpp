#pragma once

#include <string>
#include <vector>

#include "fivebar/drives/drive.hpp"
#include "fivebar/kinematics/five_bar.hpp"

namespace fivebar::drives {

/// One measured configuration of a recorded run.
struct RecordedSample {
  double time = 0.0;                                         ///< since the run's first [s]
  kinematics::Joints position = kinematics::Joints::Zero();  ///< q1, q3 unwrapped [rad]
};

/// The measured joint positions of one robot over a run, in time order.
struct RecordedRun {
  std::string robot_id;
  std::string source;  ///< where it was read from (a log file), for messages
  std::vector<RecordedSample> samples;

  /// Throws std::invalid_argument unless there is a sample, every value is finite and the times
  /// increase from 0.
  void validate() const;
};

/// Plays a recorded run back as the drives' encoders: read k returns the counters of sample k at
/// its recorded time, and each write moves on to the next sample (torques are not applied to
/// anything; the run's own times replace the write's period). Reading past the last sample is a
/// fault. Counters follow `encoders`: a run recorded with the same geometry reads back the very
/// counts it was measured from.
class PlaybackDrive final : public Drive {
 public:
  /// Throws std::invalid_argument on a bad run or encoder geometry.
  PlaybackDrive(const RecordedRun& run, const std::array<control::EncoderConfig, 2>& encoders);

  DriveStatus enable() noexcept override;
  DriveStatus disable() noexcept override;
  bool enabled() const noexcept override { return enabled_; }
  DriveStatus read(DriveState& state) noexcept override;
  /// Rejected when the torque is not finite; moves on to the next sample either way.
  DriveStatus write(const TorqueCommand& command) noexcept override;
  double time() const noexcept override;
  std::array<control::EncoderConfig, 2> encoders() const override { return encoders_; }

  /// Samples of the run.
  std::size_t size() const noexcept { return states_.size(); }

 private:
  std::array<control::EncoderConfig, 2> encoders_;
  std::vector<DriveState> states_;  ///< the run's samples as counters, made at construction
  std::size_t next_ = 0;            ///< sample the next read returns
  bool enabled_ = false;
};

}  // namespace fivebar::drives
