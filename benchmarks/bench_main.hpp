#pragma once
// The end of every benchmark's main(): run what was registered, with Google Benchmark's flags.
#include <benchmark/benchmark.h>

namespace thermomap::bench {

inline int runRegisteredBenchmarks(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace thermomap::bench
