// Scanner-to-host time mapping: jitter does not move the estimate, a clock jump resets it, one late
// scan does not; helpers for angle ticks and frequency parameters.
#include <cstdint>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include "drivers/ldmrs/client.hpp"
#include "drivers/ldmrs/time_mapper.hpp"

namespace evigrid::drivers::ldmrs {
namespace {

constexpr std::int64_t kOffsetUs = 5'000'000;  // host − sensor clock
constexpr std::int64_t kMinDelayUs = 300;

TEST(LdmrsTimeMapper, JitterDoesNotMoveTheEstimate) {
  TimeMapper m(50);
  std::mt19937 rng(3);
  std::exponential_distribution<double> jitter(1.0 / 2000.0);  // mean 2 ms extra delay
  for (int k = 0; k < 500; ++k) {
    const Timestamp sensor = from_micros(1'000'000'000 + k * 80'000);
    const auto delay = kMinDelayUs + static_cast<std::int64_t>(jitter(rng));
    m.update(sensor, sensor + Micros{kOffsetUs + delay});
    if (k >= 50) {
      // Within the window some scan came through almost undelayed.
      EXPECT_LT(m.offset().count() - kOffsetUs, 1000) << k;
      EXPECT_GE(m.offset().count() - kOffsetUs, kMinDelayUs);
    }
  }
  EXPECT_EQ(m.jumps(), 0U);
}

TEST(LdmrsTimeMapper, ClockJumpResetsOneLateScanDoesNot) {
  TimeMapper m(20, Micros{500'000}, 3);
  Timestamp sensor = from_micros(1'000'000'000);
  for (int k = 0; k < 30; ++k, sensor += Micros{80'000}) m.update(sensor, sensor + Micros{kOffsetUs + kMinDelayUs});
  // One scan 2 s late (a stall): estimate unchanged, no jump.
  m.update(sensor, sensor + Micros{kOffsetUs + 2'000'000});
  EXPECT_EQ(m.offset().count(), kOffsetUs + kMinDelayUs);
  EXPECT_EQ(m.jumps(), 0U);
  // The sensor clock is set 10 s back: host − sensor grows by 10 s, for good.
  for (int k = 0; k < 3; ++k, sensor += Micros{80'000}) {
    m.update(sensor - Micros{10'000'000}, sensor + Micros{kOffsetUs + kMinDelayUs});
  }
  EXPECT_EQ(m.jumps(), 1U);
  EXPECT_EQ(m.offset().count(), kOffsetUs + 10'000'000 + kMinDelayUs);
  // Set forward again by 10 s: an offset below the minimum resets at once.
  m.update(sensor, sensor + Micros{kOffsetUs + kMinDelayUs});
  EXPECT_EQ(m.jumps(), 2U);
  EXPECT_EQ(m.offset().count(), kOffsetUs + kMinDelayUs);
  EXPECT_EQ(m.to_host(from_micros(0)), from_micros(kOffsetUs + kMinDelayUs));
}

TEST(LdmrsTimeMapper, WhatCountsAsAJumpIsTheConfiguredThreshold) {
  // ldmrs.clock_jump_s: the sensor clock set 1 s back is a jump for a 0.5 s threshold (the
  // estimate moves at once), not for 2 s (taken as late scans: the estimate keeps the old offset).
  for (const auto& [threshold_us, jumps] : {std::pair<std::int64_t, std::uint64_t>{500'000, 1},
                                            std::pair<std::int64_t, std::uint64_t>{2'000'000, 0}}) {
    TimeMapper m(20, Micros{threshold_us}, 3);
    Timestamp sensor = from_micros(1'000'000'000);
    for (int k = 0; k < 30; ++k, sensor += Micros{80'000}) m.update(sensor, sensor + Micros{kOffsetUs + kMinDelayUs});
    for (int k = 0; k < 3; ++k, sensor += Micros{80'000}) {
      m.update(sensor - Micros{1'000'000}, sensor + Micros{kOffsetUs + kMinDelayUs});
    }
    EXPECT_EQ(m.jumps(), jumps) << threshold_us;
    EXPECT_EQ(m.offset().count(), kOffsetUs + kMinDelayUs + (jumps > 0 ? 1'000'000 : 0)) << threshold_us;
  }
}

TEST(LdmrsTimeMapper, WindowFollowsDrift) {
  TimeMapper m(10);
  Timestamp sensor = from_micros(0);
  for (int k = 0; k < 100; ++k, sensor += Micros{80'000}) {
    // Sensor clock 100 ppm slow: the offset grows 8 us per scan.
    m.update(sensor, sensor + Micros{kOffsetUs + 8 * k});
  }
  EXPECT_NEAR(static_cast<double>(m.offset().count()), kOffsetUs + 8 * 90, 1.0);
}

TEST(LdmrsAngles, TicksAreEvenClampedAndMovedInward) {
  EXPECT_EQ(start_angle_ticks(50.0), 1600);
  EXPECT_EQ(start_angle_ticks(60.0), 1600);
  EXPECT_EQ(start_angle_ticks(12.53), 400);   // 401 -> 400
  EXPECT_EQ(end_angle_ticks(-12.53), -400);   // -401 -> -400
  EXPECT_EQ(end_angle_ticks(-60.0), -1920);
  EXPECT_EQ(end_angle_ticks(-70.0), -1920);
  EXPECT_EQ(start_angle_ticks(-60.0), -1918);
  EXPECT_EQ(end_angle_ticks(50.0), 1598);
  EXPECT_EQ(frequency_param(12.5), kFrequency12_5Hz);
  EXPECT_EQ(frequency_param(25.0), kFrequency25Hz);
  EXPECT_EQ(frequency_param(50.0), kFrequency50Hz);
  EXPECT_EQ(frequency_param(10.0), 0);
}

}  // namespace
}  // namespace evigrid::drivers::ldmrs
