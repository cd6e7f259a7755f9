// The simulator's speed: every sensor stream of the default rig (IMU, LiDAR scans, RGB and
// thermal images) rendered for a stretch of a scene, in memory, nothing written. Reports the
// simulated seconds per wall second (the target: at least 1, so 60 s take at most 60 s).
#include <benchmark/benchmark.h>

#include <string>

#include "bench_main.hpp"
#include "drivers/sim/playback.hpp"
#include "drivers/sim/simulator.hpp"

namespace thermomap {
namespace {

void renderScene(benchmark::State& state, const std::string& scene) {
  drivers::sim::SimOptions o;
  o.scene = scene;
  o.duration = 5.0;
  o.staticStart = 1.0;
  const drivers::sim::Simulator sim(o);  // the scene's temperature field is built here, outside the timing
  std::size_t messages = 0;
  for (auto _ : state) {
    drivers::sim::playSequence(sim, [&](const drivers::SensorMessage&) {
      ++messages;
      return true;
    });
  }
  state.counters["realtime_factor"] = benchmark::Counter(o.duration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["messages"] = static_cast<double>(messages) / static_cast<double>(state.iterations());
}

void BM_SimulatePlaza(benchmark::State& state) { renderScene(state, "plaza"); }
void BM_SimulatePlant(benchmark::State& state) { renderScene(state, "plant"); }
BENCHMARK(BM_SimulatePlaza)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SimulatePlant)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace thermomap

int main(int argc, char** argv) { return thermomap::bench::runRegisteredBenchmarks(argc, argv); }
