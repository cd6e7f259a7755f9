// The report's parts: severity classes, matching the anomalies of two visits, a run with no
// anomalies, and run folders that lack what a report needs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "host/anomalies.hpp"
#include "host/map_export.hpp"
#include "host/report.hpp"
#include "host/report_severity.hpp"
#include "report_content.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::host {
namespace {

namespace fs = std::filesystem;
const fs::path kRoot = fs::temp_directory_path() / "thermomap_report";

Anomaly anomaly(int id, const std::string& kind, double extremeC, double surroundingC, Eigen::Vector3d at = {0, 0, 0}) {
  Anomaly a;
  a.id = id;
  a.kind = kind;
  a.maxC = extremeC;
  a.meanC = extremeC;
  a.surroundingC = surroundingC;
  a.centroid = at;
  a.boxMin = at - Eigen::Vector3d::Constant(0.2);
  a.boxMax = at + Eigen::Vector3d::Constant(0.2);
  return a;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ReportSeverity, TheDefaultTableClassesByTheTemperatureDifference) {
  const SeverityTable t = defaultSeverityTable();
  EXPECT_EQ(severityOf(anomaly(1, "hot", 20.5, 20), t), "below threshold");
  EXPECT_EQ(severityOf(anomaly(1, "hot", 22.0, 20), t), "possible deficiency");
  EXPECT_EQ(severityOf(anomaly(1, "hot", 24.0, 20), t), "probable deficiency");
  EXPECT_EQ(severityOf(anomaly(1, "hot", 34.9, 20), t), "probable deficiency");
  EXPECT_EQ(severityOf(anomaly(1, "hot", 35.0, 20), t), "serious");
  // Cold: the surroundings above the coldest voxel, with classes of their own.
  EXPECT_DOUBLE_EQ(anomalyDeltaK(anomaly(1, "cold", 17, 21)), 4.0);
  EXPECT_EQ(severityOf(anomaly(1, "cold", 17, 21), t), "probable deficiency");
  EXPECT_EQ(severityOf(anomaly(1, "cold", 14, 21), t), "serious");
  EXPECT_EQ(severityOf(anomaly(1, "cold", 20.5, 21), t), "below threshold");
  EXPECT_EQ(severityOf(anomaly(1, "hot", 30, std::nan("")), t), "unknown");
}

TEST(ReportSeverity, AYamlTableReplacesAKindsClassesAndBadOnesNameTheField) {
  fs::create_directories(kRoot);
  const fs::path good = kRoot / "severity.yaml";
  std::ofstream(good) << "hot:\n  - {from_k: 2, class: watch}\n  - {from_k: 10, class: repair now}\n";
  const SeverityTable t = readSeverityYaml(good);
  EXPECT_EQ(severityOf(anomaly(1, "hot", 25, 20), t), "watch");
  EXPECT_EQ(severityOf(anomaly(1, "hot", 31, 20), t), "repair now");
  EXPECT_EQ(severityOf(anomaly(1, "cold", 17, 21), t), "probable deficiency") << "cold keeps its default";
  const auto error = [&](const std::string& text) {
    const fs::path bad = kRoot / "bad.yaml";
    std::ofstream(bad) << text;
    try {
      readSeverityYaml(bad);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  {
    EXPECT_NE(error("hot:\n  - {from_k: 5, class: a}\n  - {from_k: 3, class: b}\n").find("hot[1].from_k: thresholds must ascend"),
              std::string::npos);
    EXPECT_NE(error("hot:\n  - {from_k: x, class: a}\n").find("hot[0].from_k: not a number"), std::string::npos);
    EXPECT_NE(error("warm: []\n").find("warm: unknown key"), std::string::npos);
    EXPECT_NE(error("cold:\n  - {from_k: 1}\n").find("cold[0]: needs from_k and class"), std::string::npos);
  }
  EXPECT_THROW(readSeverityYaml(kRoot / "none.yaml"), InputError);
}

TEST(ReportCompare, AnomaliesOfTwoVisitsAreNewGoneOrChanged) {
  const std::vector<Anomaly> now{anomaly(1, "hot", 48, 20, {0, 0, 1}), anomaly(2, "hot", 30, 20, {5, 0, 1}),
                                 anomaly(3, "cold", 17, 21, {9, 0, 1})};
  const std::vector<Anomaly> before{anomaly(1, "hot", 40, 20, {0.3, 0, 1}), anomaly(2, "hot", 30.4, 20, {5.2, 0.1, 1}),
                                    anomaly(3, "hot", 35, 20, {9, 0, 1}), anomaly(4, "cold", 18, 21, {-6, 0, 1})};
  const std::vector<report::Change> c = report::matchAnomalies(now, before);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0].status, "changed");
  EXPECT_EQ(c[0].before->id, 1);
  EXPECT_DOUBLE_EQ(c[0].deltaMaxK, 8.0);
  EXPECT_EQ(c[1].status, "unchanged");
  EXPECT_EQ(c[2].status, "new") << "a cold anomaly where a hot one was is not the same";
  EXPECT_EQ(c[3].status, "gone");
  EXPECT_EQ(c[3].before->id, 3);
  EXPECT_EQ(c[4].status, "gone");
  EXPECT_EQ(c[4].before->id, 4);
}

class ReportTest : public test::GpuTest {};

// A run folder of a 2 m x 2 m wall at 20 C with no anomalies.
fs::path quietRun() {
  const fs::path dir = kRoot / "quiet";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<MapPoint> p;
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 40; ++k) {
      MapPoint m;
      m.position = {0.05f * float(i), 0.0f, 0.05f * float(k)};
      m.rgb = {120, 120, 120};
      m.observations = 2;
      m.temperature = i < 20 ? 20.0f : std::nanf("");
      p.push_back(m);
    }
  writePly(dir / "map.ply", p);
  writeAnomaliesJson(dir / "anomalies.json", {});
  std::ofstream(dir / "summary.json") << R"({"frames": 12, "data_seconds": 1.2, "frames_per_second": 10, "realtime_factor": 1})";
  return dir;
}

TEST_F(ReportTest, ARunWithoutAnomaliesSaysSo) {
  ReportOptions o;
  o.run = quietRun();
  o.out = kRoot / "quiet_report";
  o.pdf = false;
  o.title = "Wall <east>";
  const ReportResult r = writeReport(context(), o);
  EXPECT_EQ(r.anomalies, 0u);
  EXPECT_FALSE(r.pdf.has_value());
  const std::string html = readAll(r.html);
  EXPECT_NE(html.find("No anomalies were found"), std::string::npos);
  EXPECT_EQ(html.find("anomaly-table"), std::string::npos);
  EXPECT_NE(html.find("<title>Wall &lt;east&gt;</title>"), std::string::npos) << "text is escaped";
  // Coverage: half the wall has a temperature.
  EXPECT_NE(html.find("50.0 % of the structure"), std::string::npos);
  // The run had no snapshots: the overviews were rendered from its map.ply.
  EXPECT_TRUE(fs::exists(o.out / "images" / "overview_temperature.png"));
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("rendered"), std::string::npos);
}

TEST_F(ReportTest, AFolderWithoutWhatAReportNeedsNamesTheFile) {
  const fs::path run = quietRun();
  const auto error = [&](const fs::path& missing) {
    fs::path copy = kRoot / "broken";
    fs::remove_all(copy);
    fs::copy(run, copy);
    fs::remove(copy / missing);
    ReportOptions o;
    o.run = copy;
    o.out = kRoot / "broken_report";
    o.pdf = false;
    try {
      writeReport(context(), o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("summary.json").find("summary.json"), std::string::npos);
  EXPECT_NE(error("anomalies.json").find("anomalies.json"), std::string::npos);
  EXPECT_NE(error("map.ply").find("map.ply"), std::string::npos);
}

}  // namespace
}  // namespace thermomap::host
