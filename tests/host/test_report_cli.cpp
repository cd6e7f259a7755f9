// `thermomap report` as a user runs it, checked independently (tests/report/check_report.py:
// the HTML parsed against anomalies.json, its images, a Chromium screenshot, pdftotext of the
// PDF), and the overviews of a run framed on its structure with the anomalies marked.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "support/run_cli.hpp"

namespace thermomap::host {
namespace {

namespace fs = std::filesystem;
using test::CliResult;

const fs::path kRoot = fs::temp_directory_path() / "thermomap_report_cli";

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// A short walk around the plaza (the default job's scene) at a time of day, with its snapshots.
fs::path mapRun(const std::string& name, const std::string& time) {
  const fs::path out = kRoot / name;
  fs::remove_all(out);
  const CliResult r = test::runThermomap("map --in-memory --scene plaza --duration 12 --time " + time + " --cache " +
                                         (kRoot / "cache").string() + " --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  return out;
}

CliResult check(const fs::path& run, const fs::path& report, const std::string& flags = "") {
  return test::runShell("/usr/bin/python3 " + std::string(THERMOMAP_CHECK_REPORT) + " " + run.string() + " " +
                        report.string() + " " + flags);
}

// One run serves the checks of its snapshots, its report and bad input (each map run costs
// half a minute on lavapipe).
TEST(ReportCli, ARunsOverviewsFrameItsStructureAndItsReportReadsAsHtmlAndPdf) {
  const fs::path noon = mapRun("noon", "11:46");
  const nlohmann::json anomalies = readJson(noon / "anomalies.json")["anomalies"];
  ASSERT_GE(anomalies.size(), 2u);
  // The semantic overview: geometry grey (160 less the eye-dome shading), far returns faded
  // towards the background (32), anomalies red or blue. The structure's pixels span most of the
  // frame and cover a good part of it (framed on every return they cover a sixth).
  const cv::Mat img = cv::imread((noon / "snapshots" / "overview_semantic.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  std::vector<int> xs, ys;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::max({p[0], p[1], p[2]}) >= 100) xs.push_back(x), ys.push_back(y);
    }
  ASSERT_FALSE(xs.empty());
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  const double share = double(xs.size()) / double(img.total());
  const double width = double(xs[xs.size() * 99 / 100] - xs[xs.size() / 100]) / img.cols;
  const double height = double(ys[ys.size() * 99 / 100] - ys[ys.size() / 100]) / img.rows;
  EXPECT_GT(share, 0.3) << "the structure covers " << share << " of the image";
  EXPECT_GT(width, 0.8);
  EXPECT_GT(height, 0.7);
  // Every anomaly has its close-up, and anomalies.json says which frame saw each best.
  int views = 0;
  for (const nlohmann::json& a : anomalies) {
    EXPECT_TRUE(fs::exists(noon / "snapshots" / ("anomaly_" + std::to_string(a["id"].get<int>()) + "_3d.png")));
    if (!a.contains("best_view")) continue;
    ++views;
    EXPECT_TRUE(fs::exists(noon / "snapshots" / ("anomaly_" + std::to_string(a["id"].get<int>()) + "_thermal.png")));
    EXPECT_GT(a["best_view"]["distance_m"].get<double>(), 1.0);
  }
  EXPECT_GE(views, 2) << "at least the hot ones have the cameras' pictures";
  const nlohmann::json summary = readJson(noon / "summary.json");
  EXPECT_GT(summary["evidence"]["views"].get<int>(), 0);
  EXPECT_LT(summary["evidence"]["peak_bytes"].get<double>(), 40e6);

  // The report, checked independently.
  const fs::path report = kRoot / "report";
  const CliResult r = test::runThermomap("report " + noon.string() + " --site \"Plaza, block B\" --out " + report.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("report.pdf"), std::string::npos) << r.output;
  const CliResult c = check(noon, report);
  EXPECT_EQ(c.code, 0) << c.output;

  // Bad input names what is wrong.
  const CliResult none = test::runThermomap("report " + (kRoot / "no_such_run").string() + " --out " + (kRoot / "x").string());
  EXPECT_NE(none.code, 0);
  EXPECT_NE(none.output.find("no_such_run"), std::string::npos) << none.output;
  const fs::path severity = kRoot / "severity.yaml";
  std::ofstream(severity) << "hot:\n  - {from_k: -1, class: a}\n";
  const CliResult bad = test::runThermomap("report " + noon.string() + " --severity " + severity.string() + " --out " +
                                           (kRoot / "x").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("hot[0].from_k"), std::string::npos) << bad.output;
  // Without Chromium the HTML is still written, and the command says how to get the PDF.
  const CliResult noBrowser = test::runThermomap("report " + noon.string() + " --out " + (kRoot / "nopdf").string(),
                                                 "PATH=/nonexistent");
  EXPECT_EQ(noBrowser.code, 0) << noBrowser.output;
  EXPECT_NE(noBrowser.output.find("apt-get install chromium"), std::string::npos) << noBrowser.output;
  EXPECT_TRUE(fs::exists(kRoot / "nopdf" / "index.html"));
  EXPECT_FALSE(fs::exists(kRoot / "nopdf" / "report.pdf"));
}

TEST(ReportCli, AComparisonOfTwoTimesOfDay) {
  const fs::path noon = mapRun("noon2", "11:46");
  const fs::path afternoon = mapRun("afternoon", "15:30");
  const fs::path report = kRoot / "compare";
  const CliResult r = test::runThermomap("report " + afternoon.string() + " --compare " + noon.string() + " --no-pdf --out " +
                                         report.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const CliResult c = check(afternoon, report, "--compare " + noon.string() + " --no-browser");
  EXPECT_EQ(c.code, 0) << c.output;
  std::ifstream in(report / "index.html");
  std::stringstream html;
  html << in.rdbuf();
  EXPECT_NE(html.str().find("3.73 h later"), std::string::npos) << "15:30 against 11:46";
}

}  // namespace
}  // namespace thermomap::host
