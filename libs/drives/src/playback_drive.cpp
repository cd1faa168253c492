#include "fivebar/drives/playback_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace fivebar::drives {
namespace {

/// The counter value of `encoder` at `angle` [rad]: the nearest count, wrapped.
std::uint32_t counts_at(const control::EncoderConfig& encoder, double angle) {
  const std::uint64_t mask =
      encoder.counter_bits == 32 ? 0xFFFFFFFFull : (std::uint64_t{1} << encoder.counter_bits) - 1;
  const auto count = static_cast<std::int64_t>(std::llround(
      angle * static_cast<double>(encoder.counts_per_turn) / (2.0 * std::numbers::pi)));
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(count) + encoder.zero_count) &
                                    mask);
}

}  // namespace

void RecordedRun::validate() const {
  const std::string where = "recorded run of " + robot_id + " (" + source + "): ";
  if (samples.empty()) throw std::invalid_argument(where + "no sample");
  if (samples.front().time != 0.0) throw std::invalid_argument(where + "does not start at 0 s");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const RecordedSample& sample = samples[i];
    if (!std::isfinite(sample.time) || !sample.position.allFinite()) {
      throw std::invalid_argument(where + "sample " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && !(sample.time > samples[i - 1].time)) {
      throw std::invalid_argument(where + "the time of sample " + std::to_string(i) +
                                  " does not increase");
    }
  }
}

PlaybackDrive::PlaybackDrive(const RecordedRun& run,
                             const std::array<control::EncoderConfig, 2>& encoders)
    : encoders_(encoders) {
  run.validate();
  for (const auto& encoder : encoders_) encoder.validate();
  states_.reserve(run.samples.size());
  for (const RecordedSample& sample : run.samples) {
    states_.push_back(
        {{counts_at(encoders_[0], sample.position[0]), counts_at(encoders_[1], sample.position[1])},
         sample.time});
  }
}

DriveStatus PlaybackDrive::enable() noexcept {
  enabled_ = true;
  return {};
}

DriveStatus PlaybackDrive::disable() noexcept {
  enabled_ = false;
  return {};
}

DriveStatus PlaybackDrive::read(DriveState& state) noexcept {
  if (next_ >= states_.size()) {
    return DriveStatus::failure(DriveCode::Fault,
                                "playback: the recorded run ended after %zu samples (%.3f s)",
                                states_.size(), states_.back().time);
  }
  state = states_[next_];
  return {};
}

DriveStatus PlaybackDrive::write(const TorqueCommand& command) noexcept {
  if (next_ < states_.size()) ++next_;
  if (!command.torque.allFinite()) {
    return DriveStatus::failure(DriveCode::Rejected, "playback: torque command is not finite");
  }
  return {};
}

double PlaybackDrive::time() const noexcept {
  return states_[std::min(next_, states_.size() - 1)].time;
}

}  // namespace fivebar::drives
