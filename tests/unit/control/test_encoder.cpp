#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "fivebar/control/encoder.hpp"

namespace {

using fivebar::control::EncoderConfig;
using fivebar::control::EncoderDecoder;

constexpr double kTurn = 2.0 * std::numbers::pi;

TEST(EncoderDecoder, FirstReadingIsTheSignedDistanceFromZero) {
  EncoderDecoder decoder(EncoderConfig{4096, 32, 1000});
  EXPECT_DOUBLE_EQ(decoder.update(1000 + 1024), kTurn / 4.0);
  EncoderDecoder below(EncoderConfig{4096, 32, 1000});
  EXPECT_DOUBLE_EQ(below.update(1000 - 2048), -kTurn / 2.0);
  EXPECT_DOUBLE_EQ(below.resolution(), kTurn / 4096.0);
}

TEST(EncoderDecoder, UnwrapsAcrossTheCounterWrapBothWays) {
  for (const int bits : {32, 12}) {
    const std::uint64_t range = std::uint64_t{1} << bits;
    const auto zero = static_cast<std::uint32_t>(range - 300);
    EncoderDecoder decoder(EncoderConfig{1024, bits, zero});
    // A joint turning forward 5 turns then back 7, in steps of 37 counts: the counter wraps
    // many times (12 bits: every 4 turns; 32 bits: once, 300 counts after the start).
    std::int64_t count = 0;
    const auto raw = [&] { return static_cast<std::uint32_t>((zero + count) & (range - 1)); };
    EXPECT_DOUBLE_EQ(decoder.update(raw()), 0.0);
    for (int k = 0; k < 5 * 1024 / 37; ++k) {
      count += 37;
      ASSERT_DOUBLE_EQ(decoder.update(raw()), static_cast<double>(count) * kTurn / 1024.0)
          << bits << " bits";
    }
    for (int k = 0; k < 12 * 1024 / 37; ++k) {
      count -= 37;
      ASSERT_DOUBLE_EQ(decoder.update(raw()), static_cast<double>(count) * kTurn / 1024.0)
          << bits << " bits";
    }
    EXPECT_EQ(decoder.count(), count);
    EXPECT_LT(decoder.angle(), -6.0 * kTurn);
  }
}

TEST(EncoderDecoder, HomingSetsTheAngleOfACount) {
  EncoderDecoder decoder(EncoderConfig{1 << 17, 32, 0});
  decoder.set_position(0xFFFFFFF0u, 3.0 * kTurn);
  EXPECT_DOUBLE_EQ(decoder.update(0x10u), 3.0 * kTurn + 32.0 * kTurn / (1 << 17));
}

TEST(EncoderDecoder, RejectsBadConfigurations) {
  EXPECT_THROW(EncoderDecoder(EncoderConfig{2, 32, 0}), std::invalid_argument);
  EXPECT_THROW(EncoderDecoder(EncoderConfig{4096, 1, 0}), std::invalid_argument);
  EXPECT_THROW(EncoderDecoder(EncoderConfig{4096, 33, 0}), std::invalid_argument);
  EXPECT_THROW(EncoderDecoder(EncoderConfig{4096, 8, 256}), std::invalid_argument);
}

}  // namespace
