#pragma once
// Time is int64 nanoseconds everywhere in the API (ROS time converts exactly).
#include <cstdint>

namespace thermomap {

using Nanoseconds = std::int64_t;

constexpr Nanoseconds kNanosecondsPerSecond = 1'000'000'000;
constexpr double toSeconds(Nanoseconds t) { return static_cast<double>(t) * 1e-9; }
constexpr Nanoseconds fromSeconds(double s) { return static_cast<Nanoseconds>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

}  // namespace thermomap
