// The anomaly detector on scenes no one tuned it on: maps random yards (buildScene
// "random:SEED", seeds 1..N) at times of day drawn from the seed, each a short in-memory run as
// `thermomap map --in-memory --scene random:SEED --time HH:MM --duration S` does it (with the
// scene's emissivity zones), and reports precision and recall over all of them: matched
// detections / detections and found anomalies / planted anomalies, pooled. One line per scene
// on stdout as it finishes. THERMOMAP_BENCH_SCENES=N (default 20) and
// THERMOMAP_BENCH_SCENE_SECONDS=S (default 30) size the run.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench_main.hpp"
#include "drivers/sim/scene_zones.hpp"
#include "drivers/sim/simulator.hpp"
#include "gpu/context.hpp"
#include "host/mapping_run.hpp"

namespace thermomap {
namespace {

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

// The time of day of scene `seed`, from a hash of it: any hour, night included.
double hourOf(std::uint64_t seed) {
  std::uint64_t z = seed * 0x9e3779b97f4a7c15ULL + 0x632be59bd9b4e019ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return std::floor(static_cast<double>(z >> 11) * 0x1.0p-53 * 24 * 4) / 4;  // quarter hours
}

struct Tally {
  double planted = 0, found = 0, detected = 0, matched = 0;
};

// One scene mapped; its accuracy added to the tally.
void mapScene(gpu::Context& context, std::uint64_t seed, double seconds, Tally& tally) {
  drivers::sim::SimOptions sim;
  sim.scene = "random:" + std::to_string(seed);
  sim.hour = hourOf(seed);
  sim.duration = seconds;
  host::MapRunOptions o;
  o.simulate = sim;
  {
    drivers::sim::SimOptions zonesOnly = sim;  // the same scene and start pose, one second of it
    zonesOnly.duration = 1;
    o.site = drivers::sim::sceneEmissivityZones(drivers::sim::Simulator(zonesOnly));
    o.siteName = sim.scene + " emissivity zones";
  }
  o.out = std::filesystem::temp_directory_path() / ("thermomap-bench-random-" + std::to_string(::getpid()));
  o.snapshots = false;
  o.exports = false;
  const nlohmann::json summary = host::runMapping(context, o);
  std::filesystem::remove_all(o.out);
  const nlohmann::json& a = summary.at("accuracy");
  const double planted = a.at("anomalies_planted").get<double>(), found = a.at("anomalies_found").get<double>();
  const double detected = a.at("anomalies_detected").get<double>();
  const double matched = std::round(a.at("anomaly_precision").get<double>() * detected);
  tally.planted += planted;
  tally.found += found;
  tally.detected += detected;
  tally.matched += matched;
  const int minutes = static_cast<int>(std::lround(sim.hour * 60));
  std::printf("%-10s %02d:%02d  planted %2.0f found %2.0f  detected %2.0f matched %2.0f  ATE %.3f m  map RMS %.4f m\n",
              sim.scene.c_str(), minutes / 60, minutes % 60, planted, found, detected, matched,
              a.at("ate_rmse_m").is_null() ? -1.0 : a.at("ate_rmse_m").get<double>(), a.at("map_rms_m").get<double>());
  std::fflush(stdout);
}

void BM_RandomScenes(benchmark::State& state) {
  const int scenes = envInt("THERMOMAP_BENCH_SCENES", 20);
  const double seconds = envInt("THERMOMAP_BENCH_SCENE_SECONDS", 30);
  gpu::Context context;
  Tally t;
  for (auto _ : state)
    for (int seed = 1; seed <= scenes; ++seed) mapScene(context, static_cast<std::uint64_t>(seed), seconds, t);
  state.counters["scenes"] = scenes;
  state.counters["planted"] = t.planted;
  state.counters["detected"] = t.detected;
  state.counters["precision"] = t.detected > 0 ? t.matched / t.detected : 0;
  state.counters["recall"] = t.planted > 0 ? t.found / t.planted : 0;
  std::printf("over %d scenes: precision %.3f (%.0f of %.0f detections), recall %.3f (%.0f of %.0f planted)\n", scenes,
              state.counters["precision"].value, t.matched, t.detected, state.counters["recall"].value, t.found, t.planted);
}
BENCHMARK(BM_RandomScenes)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace thermomap

int main(int argc, char** argv) { return thermomap::bench::runRegisteredBenchmarks(argc, argv); }
