#pragma once
// The real recorded data sets in ../shared/data (see its README). CMake looks for them beside
// the checkout (THERMOMAP_SHARED_DATA); a test that needs them is skipped, loudly, where this
// machine has none.
#include <gtest/gtest.h>

#include <filesystem>

namespace thermomap::test {

inline std::filesystem::path sharedData(const char* set) { return std::filesystem::path(THERMOMAP_SHARED_DATA) / set; }

}  // namespace thermomap::test

#define THERMOMAP_REQUIRE_SHARED_DATA(path)                                                        \
  if (!std::filesystem::exists(path))                                                              \
  GTEST_SKIP() << "real data set not found: " << (path)                                            \
               << " (configure with -DTHERMOMAP_SHARED_DATA=/path/to/shared/data)"
