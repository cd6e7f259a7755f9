// HostClockMapper: device stamps onto the host clock from arrival times, following a drifting
// device clock in either direction and ignoring late arrivals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "drivers/host_clock.hpp"

using namespace thermomap;

namespace {

// Worst mapping error (ns) after the first second, for a device clock running `ppm` fast
// against the host, with arrival latencies of 0.2 .. 20 ms (mostly small, some large).
double worstError(double ppm) {
  drivers::HostClockMapper mapper(100.0);
  std::mt19937 rng(3);
  std::exponential_distribution<double> latency(1.0 / 2e6);  // mean 2 ms
  const Nanoseconds deviceStart = 123'456'789'000, hostStart = 1'700'000'000'000'000'000;
  double worst = 0;
  for (int i = 0; i < 30 * 25; ++i) {  // 30 s at 25 Hz
    const Nanoseconds hostTrue = hostStart + i * 40'000'000LL;
    const auto device = deviceStart + static_cast<Nanoseconds>(static_cast<double>(i) * 40e6 * (1 + ppm * 1e-6));
    const auto arrival = hostTrue + 200'000 + static_cast<Nanoseconds>(std::min(20e6, latency(rng)));
    const Nanoseconds mapped = mapper.map(device, arrival);
    EXPECT_GE(arrival, mapped);  // never stamped after it arrived
    if (i >= 25) worst = std::max(worst, std::abs(static_cast<double>(mapped - hostTrue)));
  }
  return worst;
}

}  // namespace

TEST(HostClockMapper, FollowsDriftWithinTheSmallestLatency) {
  EXPECT_LT(worstError(0), 1.0e6);    // within 1 ms of the truth (the minimum latency is 0.2 ms)
  EXPECT_LT(worstError(40), 1.5e6);   // device fast: the minimum follows at once
  EXPECT_LT(worstError(-40), 1.5e6);  // device slow: followed through the drift allowance
}

TEST(HostClockMapper, ResetAfterTheDeviceClockRestarts) {
  drivers::HostClockMapper mapper;
  EXPECT_EQ(mapper.map(1'000'000'000, 5'001'000'000), 5'001'000'000);
  EXPECT_EQ(mapper.offset(), 4'001'000'000);
  EXPECT_EQ(mapper.map(1'040'000'000, 5'040'500'000), 5'040'500'000);  // smaller latency wins
  EXPECT_EQ(mapper.map(1'080'000'000, 5'090'000'000), 5'080'504'000);  // late arrival ignored (+4 us drift allowance)
  EXPECT_EQ(mapper.map(10'000, 6'000'000'000), 6'000'000'000);          // device clock went back: start over
}
