#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fivebar/control/encoder.hpp"

namespace fivebar::drives {

using Vec2 = Eigen::Vector2d;

/// How a drive call went.
enum class DriveCode : std::uint8_t {
  Ok,
  Rejected,  ///< the command was not applied (not finite): the drive applies zero torque
  Fault,     ///< the drive cannot go on: its position or its motion is unknown
};

/// The outcome of a drive call with its reason in a fixed-size buffer, so that it is made and
/// copied in the cycle without allocating.
struct DriveStatus {
  static constexpr std::size_t kMessageSize = 96;  ///< with the NUL

  DriveCode code = DriveCode::Ok;
  std::array<char, kMessageSize> text{};  ///< NUL-terminated, empty when Ok

  /// A failure with its reason, printf-formatted and cut at kMessageSize - 1 characters.
  [[gnu::format(printf, 2, 3)]] static DriveStatus failure(DriveCode code, const char* format,
                                                           ...) noexcept;
  bool ok() const noexcept { return code == DriveCode::Ok; }
  std::string_view message() const noexcept;
};

/// What a drive reads: the raw encoder counters of both motors at one instant of its clock.
struct DriveState {
  std::array<std::uint32_t, 2> counts{0, 0};  ///< motor 1 (q1), motor 2 (q3), modulo 2^bits
  double time = 0.0;                          ///< drive clock at the reading [s]
};

/// What a drive is told: the torques of both motors, held until the next write.
struct TorqueCommand {
  Vec2 torque = Vec2::Zero();  ///< [N m]
  double period = 0.0;         ///< time until the next write [s]
};

/// The robot's drives as the executor sees them (the role of a ros2_control hardware component):
/// a power stage to enable, encoders to read, torques to write, a clock. The cyclic calls (all
/// but encoders()) return a status instead of throwing and neither allocate nor block. A
/// simulated or recorded drive's clock advances by each write's period; a real drive's runs on
/// its own. Construction (setup) throws on bad settings.
class Drive {
 public:
  virtual ~Drive() = default;

  /// Power stage on: torque commands apply from now.
  virtual DriveStatus enable() noexcept = 0;
  /// Power stage off: zero torque whatever the command.
  virtual DriveStatus disable() noexcept = 0;
  virtual bool enabled() const noexcept = 0;
  /// The encoders now. On failure `state` is left as it was.
  virtual DriveStatus read(DriveState& state) noexcept = 0;
  /// Applies `command` (when enabled) for its period.
  virtual DriveStatus write(const TorqueCommand& command) noexcept = 0;
  /// Drive clock now: the time of the next reading [s].
  virtual double time() const noexcept = 0;
  /// Geometry of the encoder counters of motor 1 and motor 2.
  virtual std::array<control::EncoderConfig, 2> encoders() const = 0;

 protected:
  Drive() = default;
  Drive(const Drive&) = default;
  Drive& operator=(const Drive&) = default;
};

}  // namespace fivebar::drives
