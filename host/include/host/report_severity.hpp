#pragma once
// Severity classes of anomalies from their temperature difference to the surroundings (the
// delta-T practice of electrical and building thermography): a hot anomaly's delta is its
// hottest voxel above the surroundings' median, a cold one's the surroundings' median above its
// coldest voxel. Each kind has its own ascending thresholds; an anomaly takes the class of the
// highest threshold its delta reaches, "below threshold" under the first, "unknown" without a
// surrounding temperature. Default table (docs/report.md):
//   hot:  1 K possible deficiency, 4 K probable deficiency, 15 K serious
//   cold: 1 K possible deficiency, 3 K probable deficiency, 6 K serious
// A YAML file replaces it: `hot: [{from_k: 1, class: "..."}, ...]` and `cold: [...]` (either may be
// left out to keep its default).
#include <filesystem>
#include <string>
#include <vector>

#include "host/anomalies.hpp"

namespace thermomap::host {

struct SeverityClass {
  double fromK = 0;
  std::string name;
};

struct SeverityTable {
  std::vector<SeverityClass> hot, cold;  // ascending fromK
};

SeverityTable defaultSeverityTable();
// InputError naming the file and the field.
SeverityTable readSeverityYaml(const std::filesystem::path& path);

double anomalyDeltaK(const Anomaly& a);  // NaN without a surrounding temperature
std::string severityOf(const Anomaly& a, const SeverityTable& table);

}  // namespace thermomap::host
