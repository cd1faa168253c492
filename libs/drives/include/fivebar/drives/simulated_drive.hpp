#pragma once

#include "fivebar/drives/drive.hpp"
#include "fivebar/sim/plant.hpp"

namespace fivebar::drives {

/// The encoder geometry of the simulated plant's counters (motor 1, motor 2).
std::array<control::EncoderConfig, 2> encoders_of(const sim::PlantOptions& plant);

/// The simulated robot (sim::Plant) as a drive: each write holds the torque over its period and
/// integrates the plant over it, so the drive clock is plant time.
class SimulatedDrive final : public Drive {
 public:
  /// The plant at rest at q0, drives off. Throws model::ModelError as sim::Plant does.
  SimulatedDrive(const model::RobotModel& robot, const sim::PlantOptions& options,
                 const kinematics::Joints& q0);

  DriveStatus enable() noexcept override;
  DriveStatus disable() noexcept override;
  bool enabled() const noexcept override { return plant_.enabled(); }
  DriveStatus read(DriveState& state) noexcept override;
  /// Rejected (zero torque applied, plant advanced) when the torque or period is not finite;
  /// Fault when the plant cannot advance (forward dynamics undefined).
  DriveStatus write(const TorqueCommand& command) noexcept override;
  double time() const noexcept override { return plant_.time(); }
  std::array<control::EncoderConfig, 2> encoders() const override;

  /// The plant, for tests and logs (true state, not what a controller may see).
  const sim::Plant& plant() const noexcept { return plant_; }

 private:
  sim::Plant plant_;
};

}  // namespace fivebar::drives
