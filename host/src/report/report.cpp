#include "host/report.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <regex>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "host/chromium.hpp"
#include "host/gis_export.hpp"
#include "host/map_compare.hpp"
#include "host/run_snapshots.hpp"
#include "host/snapshot.hpp"
#include "report_content.hpp"

namespace thermomap::host {
namespace {

using report::Run;

nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open (not a run folder of thermomap map?)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not JSON: " + e.what());
  }
}

// A simulated scene's solar time, from its truth mesh's header ("... scene 'plaza' at 11:46, ...").
std::optional<std::pair<double, std::string>> sceneTime(const std::filesystem::path& truth) {
  std::ifstream in(truth / "scene.ply", std::ios::binary);
  std::string line;
  static const std::regex at("simulated scene '([^']*)' at ([0-9]{2}):([0-9]{2})");
  for (int k = 0; k < 8 && std::getline(in, line); ++k) {
    std::smatch m;
    if (std::regex_search(line, m, at))
      return std::make_pair(std::stod(m[2]) + std::stod(m[3]) / 60.0,
                            m[2].str() + ":" + m[3].str() + " local solar time (simulated scene '" + m[1].str() + "')");
  }
  return std::nullopt;
}

std::string utcTime(std::int64_t epochNs) {
  const std::time_t t = std::time_t(epochNs / 1000000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

Run readRun(const std::filesystem::path& dir) {
  Run r;
  r.dir = dir;
  r.name = std::filesystem::absolute(dir).lexically_normal().filename().string();
  if (r.name.empty()) r.name = std::filesystem::absolute(dir).parent_path().filename().string();
  if (!std::filesystem::is_directory(dir)) throw InputError(dir.string() + ": not a run folder (no such directory)");
  r.summary = readJson(dir / "summary.json");
  if (!std::filesystem::exists(dir / "anomalies.json")) throw InputError((dir / "anomalies.json").string() + ": missing");
  GisMap map = readGisMap(dir);
  r.points = std::move(map.points);
  r.anomalyOf = std::move(map.anomalyOf);
  r.anomalies = std::move(map.anomalies);
  if (r.summary.contains("accuracy"))
    for (const nlohmann::json& m : r.summary["accuracy"].value("anomaly_matches", nlohmann::json::array()))
      r.labels[m.at("id").get<int>()] = m.value("label", std::string());
  if (r.summary.contains("truth"))
    if (const auto t = sceneTime(r.summary["truth"].get<std::string>())) {
      r.solarHour = t->first;
      r.time = t->second;
    }
  if (r.time.empty() && r.summary.contains("map_epoch_ns")) r.time = "started " + utcTime(r.summary["map_epoch_ns"].get<std::int64_t>());
  if (r.time.empty()) r.time = "not recorded";
  r.coverage = thermalCoverage(r.points);  // of the structure the overviews frame
  return r;
}

// Copies `from` into images/ as `name`; the page's relative path, or empty where there is none.
std::string copyImage(const std::filesystem::path& from, const std::filesystem::path& out, const std::string& name) {
  if (!std::filesystem::exists(from) || std::filesystem::file_size(from) == 0) return {};
  std::filesystem::copy_file(from, out / "images" / name, std::filesystem::copy_options::overwrite_existing);
  return "images/" + name;
}

// The overviews and close-ups: the run's snapshots, or rendered here where the run has none.
void gatherImages(gpu::Context& context, const Run& run, const ReportOptions& o, report::Page& page,
                  std::vector<std::string>& notes) {
  const std::filesystem::path snaps = run.dir / "snapshots";
  bool complete = std::filesystem::exists(snaps / "overview_temperature.png");
  for (const Anomaly& a : run.anomalies) complete = complete && std::filesystem::exists(snaps / closeUpName(a.id));
  std::filesystem::path from = snaps;
  if (!complete && !run.points.empty()) {
    from = o.out / "images" / "rendered";
    RunSnapshotOptions ro;
    if (run.summary.contains("configuration")) ro.voxelSize = run.summary["configuration"].value("voxel_size_m", 0.05);
    writeRunSnapshots(context, from, run.points, run.anomalyOf, run.anomalies, ro);
    notes.push_back("the run folder has no complete snapshots: rendered them from its map.ply");
  }
  for (const char* name : {"overview_temperature.png", "overview_rgb.png"})
    if (std::string rel = copyImage(from / name, o.out, name); !rel.empty()) page.overviews.push_back(rel);
  for (const Anomaly& a : run.anomalies) {
    report::AnomalyImages& im = page.images[a.id];
    im.closeUp = copyImage(from / closeUpName(a.id), o.out, closeUpName(a.id));
    for (const char* camera : {"thermal", "rgb"}) {
      const std::string name = "anomaly_" + std::to_string(a.id) + "_" + camera + ".png";
      (std::string(camera) == "thermal" ? im.thermal : im.rgb) = copyImage(snaps / name, o.out, name);
    }
  }
  if (from != snaps) std::filesystem::remove_all(from);
}

report::Comparison compareRuns(const Run& run, const Run& other) {
  report::Comparison c;
  c.other = &other;
  AlignOptions ao;
  ao.finalDistance = 2 * ao.voxelSize;
  ao.maxDistance = 6 * ao.voxelSize;
  Alignment al;
  try {
    al = alignMaps(run.points, other.points, Eigen::Isometry3d::Identity(), ao);
  } catch (const InputError& e) {
    throw InputError("--compare: '" + other.dir.string() + "' onto '" + run.dir.string() + "': " + e.what());
  }
  c.T_run_other = al.T_ref_map;
  c.rms = al.rms;
  c.overlap = al.overlap;
  c.otherAnomalies = other.anomalies;
  transformAnomalies(c.T_run_other, c.otherAnomalies);
  c.changes = report::matchAnomalies(run.anomalies, c.otherAnomalies);
  if (run.solarHour && other.solarHour) c.hoursApart = *run.solarHour - *other.solarHour;
  return c;
}

std::string nowUtc() {
  const auto now = std::chrono::system_clock::now();
  return utcTime(std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count());
}

}  // namespace

namespace report {

std::string labelOf(const Run& run, const Anomaly& a) {
  if (const auto it = run.labels.find(a.id); it != run.labels.end() && !it->second.empty()) return it->second;
  if (a.shape == "line") return "thin cold line (crack?)";
  return a.kind == "hot" ? "hot region" : "cold region (damp?)";
}

std::vector<Change> matchAnomalies(const std::vector<Anomaly>& now, const std::vector<Anomaly>& before) {
  std::vector<Change> out;
  std::vector<char> used(before.size(), 0);
  const auto near = [](const Anomaly& a, const Anomaly& b) {
    if (a.kind != b.kind) return false;
    if ((a.centroid - b.centroid).norm() <= 1.0) return true;
    return (a.boxMin.array() <= b.boxMax.array()).all() && (b.boxMin.array() <= a.boxMax.array()).all();
  };
  for (const Anomaly& a : now) {
    std::size_t best = before.size();
    for (std::size_t k = 0; k < before.size(); ++k)
      if (!used[k] && near(a, before[k]) &&
          (best == before.size() || (before[k].centroid - a.centroid).norm() < (before[best].centroid - a.centroid).norm()))
        best = k;
    Change c;
    c.now = &a;
    if (best == before.size()) {
      c.status = "new";
    } else {
      used[best] = 1;
      c.before = &before[best];
      c.deltaMaxK = a.maxC - before[best].maxC;
      c.status = std::isfinite(c.deltaMaxK) && std::abs(c.deltaMaxK) >= 1.0 ? "changed" : "unchanged";
    }
    out.push_back(c);
  }
  for (std::size_t k = 0; k < before.size(); ++k)
    if (!used[k]) {
      Change c;
      c.status = "gone";
      c.before = &before[k];
      out.push_back(c);
    }
  return out;
}

}  // namespace report

ReportResult writeReport(gpu::Context& context, const ReportOptions& o) {
  if (o.out.empty()) throw UsageError("report: --out DIR is required");
  const Run run = readRun(o.run);
  std::optional<Run> other;
  if (!o.compare.empty()) other = readRun(o.compare);
  ReportResult result;
  std::filesystem::create_directories(o.out / "images");
  report::Page page;
  page.title = o.title;
  page.site = o.site;
  page.generated = nowUtc();
  page.run = &run;
  gatherImages(context, run, o, page, result.notes);
  for (const Anomaly& a : run.anomalies) page.severity[a.id] = severityOf(a, o.severity);
  for (const auto& [kind, classes] : {std::pair{"hot", &o.severity.hot}, std::pair{"cold", &o.severity.cold}})
    for (const SeverityClass& c : *classes) {
      char from[32];
      std::snprintf(from, sizeof from, "%g", c.fromK);
      page.severityTable.emplace_back(std::string(kind) + ", delta from " + from + " K", c.name);
    }
  if (other) page.comparison = compareRuns(run, *other);
  result.html = o.out / "index.html";
  const std::string html = report::pageHtml(page);
  writeFileAtomically(result.html.string(), [&](std::ostream& out) { out << html; });
  result.anomalies = run.anomalies.size();
  if (!o.pdf) return result;
  const std::optional<std::filesystem::path> chromium = findChromium(o.chromium);
  if (!chromium) {
    result.notes.push_back(std::string("no PDF: Chromium not found (") + kChromiumHint + "); the HTML is written");
    return result;
  }
  result.pdf = o.out / "report.pdf";
  printToPdf(*chromium, result.html, *result.pdf);
  return result;
}

}  // namespace thermomap::host
