#pragma once

#include <cstdint>

namespace fivebar::control {

/// Geometry of one encoder counter.
struct EncoderConfig {
  std::int64_t counts_per_turn = 1 << 17;  ///< [counts/turn]
  int counter_bits = 32;                   ///< the counter wraps modulo 2^bits, bits in [2, 32]
  std::uint32_t zero_count = 0;            ///< counter value at joint angle 0 [counts]

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Turns the readings of a wrapping counter into an unwrapped multi-turn angle. Between two
/// readings the counter must move by less than half its range (2^(bits-1) counts).
class EncoderDecoder {
 public:
  /// Throws std::invalid_argument on a bad configuration.
  explicit EncoderDecoder(const EncoderConfig& config);

  /// Angle of this reading [rad]. The first reading is taken as the signed distance from
  /// zero_count (within half the counter range), the next ones add the wrapped difference.
  double update(std::uint32_t raw);
  /// Declares that the current counter value `raw` is at `angle` [rad] (homing).
  void set_position(std::uint32_t raw, double angle);
  /// Last decoded angle [rad].
  double angle() const;
  /// Unwrapped count since angle 0 [counts].
  std::int64_t count() const { return count_; }
  /// Angle of one count [rad].
  double resolution() const { return radians_per_count_; }
  bool initialized() const { return initialized_; }

 private:
  /// raw - reference as a signed count modulo the counter range.
  std::int64_t signed_difference(std::uint32_t raw, std::uint32_t reference) const;

  EncoderConfig config_;
  std::uint64_t mask_;
  double radians_per_count_;
  double offset_ = 0.0;  ///< angle of count 0 after homing [rad]
  std::int64_t count_ = 0;
  std::uint32_t last_raw_ = 0;
  bool initialized_ = false;
};

}  // namespace fivebar::control
