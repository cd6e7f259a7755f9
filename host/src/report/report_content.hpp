#pragma once
// What a report shows, gathered from run folders (report.cpp) and written as HTML (report_html.cpp).
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "host/anomalies.hpp"
#include "host/map_point.hpp"

namespace thermomap::host::report {

struct Run {
  std::filesystem::path dir;
  std::string name;  // the folder's name
  nlohmann::json summary;
  std::vector<Anomaly> anomalies;
  std::vector<MapPoint> points;
  std::vector<int> anomalyOf;            // per point (empty where map.ply has no anomaly ids)
  std::map<int, std::string> labels;     // planted labels of the anomalies that matched the truth
  std::string time;                      // when it was recorded, in words
  std::optional<double> solarHour;       // a simulated scene's local solar time
  double coverage = 0;                   // structure voxels with a temperature, 0..1
};

// The anomaly's label: the planted one where the truth matched it, else its kind in words.
std::string labelOf(const Run& run, const Anomaly& a);

struct AnomalyImages {
  std::string closeUp, thermal, rgb;  // relative to the page; empty where there is none
};

struct Change {
  std::string status;  // "new", "gone", "changed", "unchanged"
  const Anomaly* now = nullptr;     // in the reported run
  const Anomaly* before = nullptr;  // in the compared run (moved into the reported run's frame)
  double deltaMaxK = 0;             // now - before, where both
};

struct Comparison {
  const Run* other = nullptr;
  Eigen::Isometry3d T_run_other = Eigen::Isometry3d::Identity();
  double rms = 0, overlap = 0;
  std::vector<Anomaly> otherAnomalies;  // in the reported run's frame
  std::vector<Change> changes;
  std::optional<double> hoursApart;     // time of day, reported minus compared
};

struct Page {
  std::string title, site, generated;
  const Run* run = nullptr;
  std::vector<std::string> overviews;             // image paths
  std::map<int, AnomalyImages> images;            // by anomaly id
  std::map<int, std::string> severity;            // by anomaly id
  std::vector<std::pair<std::string, std::string>> severityTable;  // kind: class rows, for the legend
  std::optional<Comparison> comparison;
};

std::string pageHtml(const Page& page);

// Anomalies of two runs in one frame: the same kind, and centroids within a metre (or their boxes
// overlapping). A matched pair differing by 1 K or more in its extreme is "changed".
std::vector<Change> matchAnomalies(const std::vector<Anomaly>& now, const std::vector<Anomaly>& before);

}  // namespace thermomap::host::report
