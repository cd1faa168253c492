#include "fivebar/control/encoder.hpp"

#include <numbers>
#include <stdexcept>

namespace fivebar::control {

void EncoderConfig::validate() const {
  if (counts_per_turn < 4 || counts_per_turn > (std::int64_t{1} << 40)) {
    throw std::invalid_argument("encoder: counts_per_turn must be in [4, 2^40]");
  }
  if (counter_bits < 2 || counter_bits > 32) {
    throw std::invalid_argument("encoder: counter_bits must be in [2, 32]");
  }
  if (counter_bits < 32 && zero_count >= (std::uint64_t{1} << counter_bits)) {
    throw std::invalid_argument("encoder: zero_count does not fit in the counter");
  }
}

EncoderDecoder::EncoderDecoder(const EncoderConfig& config)
    : config_((config.validate(), config)),
      mask_(config.counter_bits == 32 ? 0xFFFFFFFFull
                                      : (std::uint64_t{1} << config.counter_bits) - 1),
      radians_per_count_(2.0 * std::numbers::pi / static_cast<double>(config.counts_per_turn)) {}

std::int64_t EncoderDecoder::signed_difference(std::uint32_t raw, std::uint32_t reference) const {
  const std::uint64_t difference = (std::uint64_t{raw} - std::uint64_t{reference}) & mask_;
  const std::uint64_t half = (mask_ >> 1) + 1;
  return difference >= half
             ? static_cast<std::int64_t>(difference) - static_cast<std::int64_t>(mask_ + 1)
             : static_cast<std::int64_t>(difference);
}

double EncoderDecoder::update(std::uint32_t raw) {
  count_ = initialized_ ? count_ + signed_difference(raw, last_raw_)
                        : signed_difference(raw, config_.zero_count);
  last_raw_ = raw;
  initialized_ = true;
  return angle();
}

void EncoderDecoder::set_position(std::uint32_t raw, double angle) {
  count_ = 0;
  last_raw_ = raw;
  offset_ = angle;
  initialized_ = true;
}

double EncoderDecoder::angle() const {
  return offset_ + static_cast<double>(count_) * radians_per_count_;
}

}  // namespace fivebar::control
