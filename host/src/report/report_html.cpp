// The report page: plain HTML and CSS (print-friendly, A4), images beside it, no scripts.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "host/report_severity.hpp"
#include "report_content.hpp"

namespace thermomap::host::report {
namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string signedFixed(double v, int digits) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.*f", digits, v);
  return buf;
}

std::string kindText(const Anomaly& a) { return a.kind + (a.shape == "line" ? " line" : " region"); }

const char* kStyle = R"(
body { font-family: "Liberation Sans", Arial, sans-serif; color: #1d1d1d; margin: 24px; font-size: 11pt; }
h1 { font-size: 20pt; margin: 0 0 4px 0; }
h2 { font-size: 14pt; border-bottom: 2px solid #c0392b; padding-bottom: 2px; margin-top: 22px; }
.meta { color: #555; margin: 2px 0; }
img { max-width: 100%; border: 1px solid #ccc; }
figure { margin: 6px 0; }
figcaption { font-size: 9pt; color: #555; }
table { border-collapse: collapse; width: 100%; font-size: 9pt; margin: 6px 0; }
th, td { border: 1px solid #bbb; padding: 3px 5px; text-align: right; }
th { background: #eee; }
td.text, th.text { text-align: left; }
tr.hot td.id { background: #f6d5d1; } tr.cold td.id { background: #d3e2f7; }
.evidence { display: flex; gap: 8px; flex-wrap: wrap; }
.evidence figure { flex: 1 1 30%; min-width: 200px; }
.missing { color: #777; font-style: italic; border: 1px dashed #bbb; padding: 20px; text-align: center; }
section.anomaly { page-break-inside: avoid; break-inside: avoid; }
pre { background: #f5f5f5; padding: 8px; font-size: 8pt; white-space: pre-wrap; }
@page { size: A4; margin: 12mm; }
)";

std::string image(const std::string& src, const std::string& alt, const std::string& caption) {
  if (src.empty()) return "<figure><div class=\"missing\">" + escape(caption) + ": not kept for this run</div></figure>";
  return "<figure><img src=\"" + escape(src) + "\" alt=\"" + escape(alt) + "\"><figcaption>" + escape(caption) +
         "</figcaption></figure>";
}

double number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

void summaryTable(std::ostream& h, const Page& p) {
  const Run& run = *p.run;
  if (run.anomalies.empty()) {
    h << "<p id=\"no-anomalies\">No anomalies were found in this run: no hot or cold region and no thin cold line "
         "stood out from its surroundings by the configured thresholds.</p>\n";
    return;
  }
  h << "<table id=\"anomaly-table\"><thead><tr><th>id</th><th class=\"text\">kind</th><th class=\"text\">label</th>"
       "<th>x (m)</th><th>y (m)</th><th>z (m)</th><th>area (m&sup2;)</th><th>max (&deg;C)</th><th>mean (&deg;C)</th>"
       "<th>delta (K)</th><th class=\"text\">severity</th><th>first seen (s)</th><th>last seen (s)</th>"
       "<th>observations</th></tr></thead><tbody>\n";
  for (const Anomaly& a : run.anomalies) {
    h << "<tr class=\"" << a.kind << "\" data-id=\"" << a.id << "\"><td class=\"id\">" << a.id << "</td><td class=\"text\">"
      << kindText(a) << "</td><td class=\"text\">" << escape(labelOf(run, a)) << "</td><td>" << fixed(a.centroid.x(), 2)
      << "</td><td>" << fixed(a.centroid.y(), 2) << "</td><td>" << fixed(a.centroid.z(), 2) << "</td><td>"
      << fixed(a.areaM2, 2) << "</td><td>" << fixed(a.maxC, 1) << "</td><td>" << fixed(a.meanC, 1) << "</td><td>"
      << fixed(anomalyDeltaK(a), 1) << "</td><td class=\"text\">" << escape(p.severity.at(a.id)) << "</td><td>"
      << fixed(a.firstSeenS, 1) << "</td><td>" << fixed(a.lastSeenS, 1) << "</td><td>" << a.views << "</td></tr>\n";
  }
  h << "</tbody></table>\n<p class=\"meta\">Coordinates: the anomaly's centroid in the map frame (metres). "
       "Delta: a hot anomaly's hottest voxel above the median of its surroundings on the same surface, a cold "
       "one's surroundings above its coldest voxel. Observations: thermal samples of its most observed voxel.</p>\n";
}

void anomalySections(std::ostream& h, const Page& p) {
  const Run& run = *p.run;
  for (const Anomaly& a : run.anomalies) {
    const AnomalyImages& im = p.images.at(a.id);
    h << "<section class=\"anomaly\" id=\"anomaly-" << a.id << "\"><h2>Anomaly " << a.id << ": " << escape(labelOf(run, a))
      << "</h2>\n<p>" << kindText(a) << ", " << escape(p.severity.at(a.id)) << ". Maximum " << fixed(a.maxC, 1)
      << " &deg;C" << (a.kind == "hot" ? "" : " (coldest voxel)") << ", mean " << fixed(a.meanC, 1)
      << " &deg;C, surroundings " << fixed(a.surroundingC, 1) << " &deg;C (delta " << fixed(anomalyDeltaK(a), 1)
      << " K); " << fixed(a.areaM2, 2) << " m&sup2; at (" << fixed(a.centroid.x(), 2) << ", " << fixed(a.centroid.y(), 2)
      << ", " << fixed(a.centroid.z(), 2) << ") m; seen from " << fixed(a.firstSeenS, 1) << " s to " << fixed(a.lastSeenS, 1)
      << " s, " << a.views << " thermal observations.</p>\n<div class=\"evidence\">"
      << image(im.closeUp, "3D close-up of anomaly " + std::to_string(a.id), "3D close-up along the surface normal (temperature)")
      << image(im.thermal, "thermal crop of anomaly " + std::to_string(a.id), "thermal camera, the frame that saw it best")
      << image(im.rgb, "RGB crop of anomaly " + std::to_string(a.id), "visible camera, the same frame") << "</div></section>\n";
  }
}

void runFigures(std::ostream& h, const Page& p) {
  const Run& run = *p.run;
  const nlohmann::json& s = run.summary;
  h << "<section id=\"run\"><h2>The run</h2><table><tbody>\n";
  const auto row = [&](const std::string& k, const std::string& v) {
    h << "<tr><th class=\"text\">" << k << "</th><td class=\"text\">" << v << "</td></tr>\n";
  };
  row("run folder", escape(run.name));
  row("recorded", escape(run.time));
  row("duration of the data", fixed(number(s, "data_seconds"), 1) + " s");
  row("camera frames mapped", s.contains("frames") ? std::to_string(s["frames"].get<long long>()) : "&ndash;");
  row("mapping speed", fixed(number(s, "frames_per_second"), 1) + " frames/s (" + fixed(number(s, "realtime_factor"), 2) +
                           "x real time)");
  row("voxels in the map", std::to_string(run.points.size()));
  row("coverage", fixed(100 * run.coverage, 1) +
                      " % of the structure's voxels observed by the thermal camera (the structure: the voxels of the "
                      "densely mapped 0.5 m cells, as the overviews frame it)");
  if (s.contains("accuracy")) {
    const nlohmann::json& a = s["accuracy"];
    row("accuracy (against the simulator's truth)",
        "trajectory ATE " + fixed(100 * number(a, "ate_rmse_m"), 2) + " cm; map RMS " + fixed(100 * number(a, "map_rms_m"), 2) +
            " cm; temperature within 1 K: " + fixed(100 * number(a, "temperature_within_1k"), 1) +
            " % of voxels; anomaly precision " + fixed(number(a, "anomaly_precision"), 2) + ", recall " +
            fixed(number(a, "anomaly_recall"), 2));
  } else {
    row("accuracy", "no ground truth for this run");
  }
  h << "</tbody></table></section>\n";
}

void comparisonSection(std::ostream& h, const Page& p) {
  if (!p.comparison) return;
  const Comparison& c = *p.comparison;
  const Eigen::AngleAxisd aa(c.T_run_other.rotation());
  h << "<section id=\"compare\"><h2>Changes since " << escape(c.other->name) << "</h2>\n<p>" << escape(c.other->name)
    << " (" << escape(c.other->time) << ") aligned onto " << escape(p.run->name) << " (" << escape(p.run->time)
    << ") by point-to-plane ICP of their maps: " << fixed(aa.angle() * 180 / M_PI, 3) << " deg, "
    << fixed(c.T_run_other.translation().norm(), 3) << " m, residual " << fixed(100 * c.rms, 2) << " cm, overlap "
    << fixed(100 * c.overlap, 1) << " %.";
  if (c.hoursApart)
    h << " Time of day: this run is " << fixed(std::abs(*c.hoursApart), 2) << " h " << (*c.hoursApart >= 0 ? "later" : "earlier")
      << " in the day; sunlit surfaces differ by that alone.";
  else
    h << " Time of day: not known for both runs.";
  h << "</p>\n<table id=\"change-table\"><thead><tr><th class=\"text\">status</th><th class=\"text\">kind</th>"
       "<th>id now</th><th>id before</th><th>x (m)</th><th>y (m)</th><th>z (m)</th><th>max now (&deg;C)</th>"
       "<th>max before (&deg;C)</th><th>change (K)</th></tr></thead><tbody>\n";
  for (const Change& ch : c.changes) {
    const Anomaly& a = ch.now ? *ch.now : *ch.before;
    h << "<tr class=\"" << ch.status << "\"><td class=\"text\">" << ch.status << "</td><td class=\"text\">" << kindText(a)
      << "</td><td>" << (ch.now ? std::to_string(ch.now->id) : "&ndash;") << "</td><td>"
      << (ch.before ? std::to_string(ch.before->id) : "&ndash;") << "</td><td>" << fixed(a.centroid.x(), 2) << "</td><td>"
      << fixed(a.centroid.y(), 2) << "</td><td>" << fixed(a.centroid.z(), 2) << "</td><td>"
      << (ch.now ? fixed(ch.now->maxC, 1) : "&ndash;") << "</td><td>" << (ch.before ? fixed(ch.before->maxC, 1) : "&ndash;")
      << "</td><td>" << (ch.now && ch.before ? signedFixed(ch.deltaMaxK, 1) : "&ndash;") << "</td></tr>\n";
  }
  h << "</tbody></table><p class=\"meta\">New: in this run only; gone: in " << escape(c.other->name)
    << " only; changed: the same anomaly with its extreme 1 K or more apart. Positions in this run's map frame.</p></section>\n";
}

}  // namespace

std::string pageHtml(const Page& p) {
  const Run& run = *p.run;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape(p.title)
    << "</title><style>" << kStyle << "</style></head><body>\n<header><h1>" << escape(p.title) << "</h1>\n";
  if (!p.site.empty()) h << "<p class=\"meta\" id=\"site\">Site: " << escape(p.site) << "</p>\n";
  h << "<p class=\"meta\">Run " << escape(run.name) << ", recorded " << escape(run.time) << ". Report generated "
    << escape(p.generated) << " by thermomap.</p></header>\n";
  h << "<section id=\"overview\"><h2>Site overview</h2>\n";
  for (const std::string& src : p.overviews)
    h << image(src, "site overview",
               src.find("temperature") != std::string::npos
                   ? "The map coloured by temperature; numbered boxes: the anomalies below (red hot, blue cold)"
                   : "The map in its visible colours, with the same numbered boxes");
  h << "</section>\n<section id=\"summary\"><h2>Anomalies (" << run.anomalies.size() << ")</h2>\n";
  summaryTable(h, p);
  h << "<p class=\"meta\">Severity classes:";
  for (const auto& [when, name] : p.severityTable) h << " " << escape(when) << ": " << escape(name) << ";";
  h << " below the first threshold: below threshold.</p></section>\n";
  anomalySections(h, p);
  comparisonSection(h, p);
  runFigures(h, p);
  h << "<section id=\"configuration\"><h2>Configuration</h2><pre>"
    << escape(run.summary.contains("configuration") ? run.summary["configuration"].dump(2) : "not recorded in summary.json")
    << "</pre></section>\n</body></html>\n";
  return h.str();
}

}  // namespace thermomap::host::report
