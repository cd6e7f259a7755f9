// thermomap eval-trajectory: accuracy of an estimated trajectory against ground truth (TUM
// files): SE(3)-aligned absolute trajectory error, relative drift, matched poses.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "cli/commands.hpp"
#include "core/trajectory_eval.hpp"

namespace thermomap::host {

Command addEvalTrajectoryCommand(CLI::App& app, const GlobalOptions& /*options*/) {
  struct Args {
    std::string estimate, truth, json;
  };
  auto args = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("eval-trajectory", "ATE (after SE(3) alignment) and drift of a TUM trajectory against the truth");
  c.app->add_option("--estimate", args->estimate, "Estimated trajectory (TUM)")->required();
  c.app->add_option("--truth", args->truth, "Ground-truth trajectory (TUM), interpolated at the estimate stamps")->required();
  c.app->add_option("--json", args->json, "Also write the figures as JSON to this file");
  c.run = [args] {
    const Trajectory estimate = Trajectory::readTum(args->estimate);
    const Trajectory truth = Trajectory::readTum(args->truth);
    const TrajectoryEvaluation e = evaluateTrajectory(estimate, truth);
    std::printf("matched poses: %d of %zu\n", e.matched, estimate.size());
    std::printf("ATE RMSE: %.4f m (max %.4f m)\n", e.ateRmse, e.ateMax);
    std::printf("rotation RMSE: %.3f deg\n", e.rotationRmseDeg);
    std::printf("drift: %.3f %% of %.2f m\n", e.driftPercent, e.pathLength);
    if (!args->json.empty()) {
      const nlohmann::json j = {{"matched", e.matched},
                                {"estimate_poses", estimate.size()},
                                {"ate_rmse_m", e.ateRmse},
                                {"ate_max_m", e.ateMax},
                                {"rotation_rmse_deg", e.rotationRmseDeg},
                                {"drift_percent", e.driftPercent},
                                {"path_length_m", e.pathLength}};
      writeFileAtomically(args->json, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
    }
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
