// thermomap eval: the accuracy of a mapping run against a simulated sequence's truth.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "cli/commands.hpp"
#include "host/map_eval.hpp"

namespace thermomap::host {

Command addEvalCommand(CLI::App& app, const GlobalOptions& /*options*/) {
  struct Args {
    std::string run, truth, json, errorMap;
    EvalOptions eval;
  };
  auto args = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("eval", "Accuracy of a mapping run (DIR of thermomap map) against a simulated sequence's truth");
  c.app->add_option("--run", args->run, "Output folder of thermomap map")->required();
  c.app->add_option("--truth", args->truth, "Simulated sequence folder (thermomap simulate --out)")->required();
  c.app->add_option("--json", args->json, "Also write the figures to this JSON file");
  c.app->add_option("--error-map", args->errorMap,
                    "Write the map with per-voxel distance_error (m) and temperature_error (K) scalars to this PLY");
  c.app->add_option("--surface-distance", args->eval.surfaceDistance, "Voxels this close to the mesh are surface voxels (m)")
      ->capture_default_str();
  c.app->add_option("--match-margin", args->eval.matchMargin, "Anomaly boxes grow by this for matching (m)")->capture_default_str();
  c.run = [args] {
    const Accuracy a = evaluateRun(args->run, args->truth, args->eval, args->errorMap);
    std::printf("ATE RMSE              %s m\n", a.ateRmse ? std::to_string(*a.ateRmse).c_str() : "n/a (no trajectory.tum)");
    std::printf("map to mesh           mean %.4f  RMS %.4f  p95 %.4f m  (%zu voxels)\n", a.mapMean, a.mapRms, a.mapP95, a.mapVoxels);
    std::printf("temperature within 1K %.2f %%  surface, %.2f %% apparent  (%zu observed surface voxels)\n",
                100 * a.temperatureWithin1K, 100 * a.apparentWithin1K, a.temperatureVoxels);
    std::printf("RGB MAE               %.2f levels  (%zu voxels)\n", a.rgbMae, a.rgbVoxels);
    std::printf("anomalies             precision %.2f  recall %.2f  (%zu planted, %zu found, %zu detected)\n",
                a.anomalyPrecision, a.anomalyRecall, a.anomaliesPlanted, a.anomaliesFound, a.anomaliesDetected);
    if (!args->json.empty()) {
      const nlohmann::json j = accuracyJson(a);
      writeFileAtomically(args->json, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
    }
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
