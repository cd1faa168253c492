#include "fivebar/drives/simulated_drive.hpp"

namespace fivebar::drives {
namespace {

DriveStatus status_of(sim::PlantStatus status) noexcept {
  switch (status) {
    case sim::PlantStatus::Ok:
      return {};
    case sim::PlantStatus::InvalidCommand:
      return DriveStatus::failure(DriveCode::Rejected, "simulated plant: %s",
                                  sim::to_string(status).data());
    case sim::PlantStatus::ModelFailure:
      break;
  }
  return DriveStatus::failure(DriveCode::Fault, "simulated plant: %s",
                              sim::to_string(status).data());
}

}  // namespace

std::array<control::EncoderConfig, 2> encoders_of(const sim::PlantOptions& plant) {
  return {
      control::EncoderConfig{plant.counts_per_turn, plant.counter_bits, plant.counter_offset[0]},
      control::EncoderConfig{plant.counts_per_turn, plant.counter_bits, plant.counter_offset[1]}};
}

SimulatedDrive::SimulatedDrive(const model::RobotModel& robot, const sim::PlantOptions& options,
                               const kinematics::Joints& q0)
    : plant_(robot, options, q0) {}

DriveStatus SimulatedDrive::enable() noexcept {
  plant_.enable();
  return {};
}

DriveStatus SimulatedDrive::disable() noexcept {
  plant_.disable();
  return {};
}

DriveStatus SimulatedDrive::read(DriveState& state) noexcept {
  const sim::EncoderReading reading = plant_.read_encoders();
  state.counts = reading.counts;
  state.time = reading.time;
  return {};
}

DriveStatus SimulatedDrive::write(const TorqueCommand& command) noexcept {
  // The plant moves on over the period whatever the command (a rejected one applies zero).
  const sim::PlantStatus written = plant_.write_torque(command.torque);
  const sim::PlantStatus advanced = plant_.advance(command.period);
  return status_of(advanced != sim::PlantStatus::Ok ? advanced : written);
}

std::array<control::EncoderConfig, 2> SimulatedDrive::encoders() const {
  return encoders_of(plant_.options());
}

}  // namespace fivebar::drives
