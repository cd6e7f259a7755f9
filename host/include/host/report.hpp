#pragma once
// `thermomap report`: the inspection report of a run folder of `thermomap map`, for a client.
// OUT/index.html (one file; its images beside it in OUT/images/, no network access) and
// OUT/report.pdf printed from it by headless Chromium (host/chromium.hpp). Content: the site
// overview with numbered markers, the anomaly table (as anomalies.json, with severity,
// host/report_severity.hpp), one section per anomaly (3D close-up, thermal and RGB crops of the
// frame that saw it best, figures), the run's figures (coverage, accuracy where it had truth),
// the configuration used and, with a second run, what changed. docs/report.md describes it.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "host/report_severity.hpp"

namespace thermomap::gpu {
class Context;
}

namespace thermomap::host {

struct ReportOptions {
  std::filesystem::path run, compare, out;  // compare: empty for none
  std::string title = "Thermal inspection report", site;
  SeverityTable severity = defaultSeverityTable();
  bool pdf = true;
  std::string chromium;  // empty: found (host/chromium.hpp)
};

struct ReportResult {
  std::filesystem::path html;
  std::optional<std::filesystem::path> pdf;  // none without Chromium (notes says why) or with pdf off
  std::size_t anomalies = 0;
  std::vector<std::string> notes;  // one line each: what was rendered, what is missing
};

// InputError naming the file for a run folder without summary.json, anomalies.json or map.ply.
ReportResult writeReport(gpu::Context& context, const ReportOptions& options);

}  // namespace thermomap::host
