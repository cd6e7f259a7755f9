// `thermomap view MAP --serve`: a finished map served over the Foxglove WebSocket protocol and
// to the project's page, checked by independent clients (@foxglove/ws-protocol's FoxgloveClient
// from node, Python's http.client, headless Chromium), with the safe-by-default cases: a token,
// the client limit, path traversal, a client that sends garbage.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "support/run_cli.hpp"

namespace thermomap::host {
namespace {

namespace fs = std::filesystem;
using test::CliResult;

const fs::path kRoot = fs::temp_directory_path() / "thermomap_live_view";

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A short run of the plaza with its anomalies (one per test: CTest runs them side by side).
fs::path mapRun(const std::string& name) {
  const fs::path out = kRoot / name;
  fs::remove_all(out);
  const CliResult r = test::runThermomap("map --in-memory --scene plaza --duration 6 --no-snapshots --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  return out;
}

// `thermomap view` in the background; waits for its "view: ... http://ADDR:PORT/" line.
struct Viewer {
  pid_t pid = -1;
  int port = 0;
  fs::path log;
  Viewer(const fs::path& map, const std::vector<std::string>& flags, const std::string& name) {
    fs::create_directories(kRoot);
    log = kRoot / (name + ".log");
    fs::remove(log);  // a log of an earlier run would give its port
    std::vector<std::string> args{"view", map.string(), "--serve", "127.0.0.1:0", "--duration", "120"};
    args.insert(args.end(), flags.begin(), flags.end());
    pid = test::startThermomap(args, log);
    const std::regex line("http://127\\.0\\.0\\.1:([0-9]+)/");
    for (int i = 0; i < 600 && port == 0; ++i) {
      std::smatch m;
      const std::string text = readAll(log);
      if (std::regex_search(text, m, line)) port = std::stoi(m[1]);
      else std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  ~Viewer() { test::stopChild(pid, SIGTERM); }
  std::string ws() const { return "ws://127.0.0.1:" + std::to_string(port) + "/"; }
};

int httpStatus(int port, const std::string& path, const std::string& header = "") {
  const std::string script = "import http.client,sys\nc=http.client.HTTPConnection('127.0.0.1'," + std::to_string(port) +
                             ")\nh={}\nif sys.argv[2]: k,v=sys.argv[2].split(': ',1); h[k]=v\n"
                             "c.request('GET',sys.argv[1],headers=h)\nr=c.getresponse()\nprint(r.status)\n";
  const fs::path py = kRoot / ("http_get_" + std::to_string(::getpid()) + ".py");
  std::ofstream(py) << script;
  const CliResult r = test::runShell("/usr/bin/python3 " + py.string() + " '" + path + "' '" + header + "'");
  return r.code == 0 ? std::atoi(r.output.c_str()) : -1;
}

CliResult foxgloveClient(const std::string& url, std::size_t voxels, const std::string& extra = "") {
  return test::runShell("cd " + std::string(THERMOMAP_NODE_DIR) + " && node live_client.js '" + url + "' " +
                        std::to_string(voxels) + " 60 " + extra);
}

nlohmann::json lastJsonLine(const std::string& text) {
  const std::size_t start = text.rfind("\n{");
  return nlohmann::json::parse(text.substr(start == std::string::npos ? 0 : start + 1), nullptr, false);
}

TEST(LiveView, FoxgloveClientsGetTheWholeMapAndItsAnomalies) {
  const fs::path run = mapRun("foxglove");
  const nlohmann::json summary = nlohmann::json::parse(readAll(run / "summary.json"));
  const nlohmann::json anomalies = nlohmann::json::parse(readAll(run / "anomalies.json"))["anomalies"];
  const std::size_t voxels = summary["counters"]["voxels"].get<std::size_t>();
  Viewer v(run / "map.ply", {}, "plain");
  ASSERT_GT(v.port, 0) << readAll(v.log);
  const CliResult c = foxgloveClient(v.ws(), voxels);
  ASSERT_EQ(c.code, 0) << c.output;
  const nlohmann::json r = lastJsonLine(c.output);
  ASSERT_TRUE(r.is_object()) << c.output;
  EXPECT_EQ(r["serverInfo"], "thermomap");
  EXPECT_EQ(r["voxels"].get<std::size_t>(), voxels);
  EXPECT_EQ(r["pointsWithTemperature"].get<std::size_t>(), summary["counters"]["voxels_with_temperature"].get<std::size_t>());
  std::vector<std::string> schemas;
  for (const nlohmann::json& ch : r["channels"]) schemas.push_back(ch["schemaName"]);
  for (const char* s : {"foxglove.PointCloud", "foxglove.SceneUpdate", "foxglove.PosesInFrame", "foxglove.FrameTransform",
                        "foxglove.CompressedImage"})
    EXPECT_NE(std::find(schemas.begin(), schemas.end(), s), schemas.end()) << s;
  ASSERT_EQ(r["anomalies"].size(), anomalies.size());
  for (std::size_t i = 0; i < anomalies.size(); ++i) {
    EXPECT_EQ(r["anomalies"][i]["id"], anomalies[i]["id"]);
    EXPECT_EQ(r["anomalies"][i]["kind"], anomalies[i]["kind"]);
    EXPECT_NEAR(r["anomalies"][i]["max"].get<double>(), anomalies[i]["max_temperature_C"].get<double>(), 1e-3);
  }
  EXPECT_LT(r["seconds"].get<double>(), 10.0) << "the whole map reaches a new client in seconds";
  // A client that sends garbage first is ignored, not obeyed; the next client is served as before.
  const CliResult g = foxgloveClient(v.ws(), voxels, "--garbage");
  EXPECT_EQ(g.code, 0) << g.output;
  EXPECT_EQ(lastJsonLine(g.output)["voxels"].get<std::size_t>(), voxels);
  EXPECT_EQ(foxgloveClient(v.ws(), voxels).code, 0);
}

TEST(LiveView, SafeByDefault) {
  const fs::path run = mapRun("safe");
  const std::size_t voxels = nlohmann::json::parse(readAll(run / "summary.json"))["counters"]["voxels"].get<std::size_t>();
  {
    Viewer v(run / "map.ply", {"--max-clients", "1"}, "limits");
    ASSERT_GT(v.port, 0) << readAll(v.log);
    EXPECT_EQ(httpStatus(v.port, "/"), 200);
    EXPECT_EQ(httpStatus(v.port, "/viewer.js"), 200);
    EXPECT_EQ(httpStatus(v.port, "/three.min.js"), 200);
    for (const char* path : {"/../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2fetc%2fpasswd", "/etc/passwd",
                             "/viewer.js/../../summary.json", "//etc/passwd"})
      EXPECT_EQ(httpStatus(v.port, path), 404) << path;
    // One client holds the only place: the next is refused, and the first still gets its map.
    const pid_t holder = ::fork();
    if (holder == 0) {
      ::execlp("/bin/sh", "sh", "-c",
               ("cd " + std::string(THERMOMAP_NODE_DIR) + " && node live_client.js '" + v.ws() + "' 999999999 8 > /dev/null").c_str(),
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const CliResult refused = foxgloveClient(v.ws(), voxels);
    EXPECT_NE(refused.code, 0) << refused.output;
    int status = 0;
    ::waitpid(holder, &status, 0);
    EXPECT_EQ(foxgloveClient(v.ws(), voxels).code, 0) << "the place is free again";
  }
  {
    Viewer v(run / "map.ply", {"--serve-token", "s3cret"}, "token");
    ASSERT_GT(v.port, 0) << readAll(v.log);
    EXPECT_EQ(httpStatus(v.port, "/"), 401);
    EXPECT_EQ(httpStatus(v.port, "/?token=wrong"), 401);
    EXPECT_EQ(httpStatus(v.port, "/?token=s3cret"), 200);
    EXPECT_EQ(httpStatus(v.port, "/viewer.js", "Authorization: Bearer s3cret"), 200);
    EXPECT_NE(foxgloveClient(v.ws(), voxels).code, 0) << "no token, no upgrade";
    EXPECT_EQ(foxgloveClient(v.ws() + "?token=s3cret", voxels).code, 0);
  }
  // Bad addresses are named.
  const CliResult bad = test::runThermomap("view " + (run / "map.ply").string() + " --serve 127.0.0.1:99999 --duration 1");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--serve"), std::string::npos) << bad.output;
}

TEST(LiveView, ThePageShowsTheMapInTemperatureColoursAndListsTheAnomalies) {
  const fs::path run = mapRun("page");
  const std::size_t voxels = nlohmann::json::parse(readAll(run / "summary.json"))["counters"]["voxels"].get<std::size_t>();
  const std::size_t anomalies = nlohmann::json::parse(readAll(run / "anomalies.json"))["anomalies"].size();
  Viewer v(run / "map.ply", {}, "page");
  ASSERT_GT(v.port, 0) << readAll(v.log);
  const fs::path shot = kRoot / "page.png";
  fs::remove(shot);
  const CliResult c = test::runShell("cd " + std::string(THERMOMAP_NODE_DIR) + " && node page_check.js http://127.0.0.1:" +
                                     std::to_string(v.port) + "/ " + std::to_string(voxels) + " " + shot.string() + " 120");
  ASSERT_EQ(c.code, 0) << c.output;
  const nlohmann::json r = lastJsonLine(c.output);
  EXPECT_EQ(r["voxels"].get<std::size_t>(), voxels);
  EXPECT_EQ(r["anomalies"].get<std::size_t>(), anomalies) << "the anomaly list is populated";
  ASSERT_TRUE(fs::exists(shot));
  // Map pixels in the temperature colours (inferno: red well above blue, up to its pale yellow)
  // left of the side panel.
  const CliResult px = test::runShell("/usr/bin/python3 -c \"import sys; sys.path.insert(0, '" + std::string(THERMOMAP_PNG_READER) +
                                      "'); from pngread import read_png; w,h,rows=read_png('" + shot.string() +
                                      "'); print(sum(1 for r in rows for p in r[:w-320] if p[0]>p[2]+40 and p[0]>90))\"");
  EXPECT_GT(std::atoi(px.output.c_str()), 2000) << px.output;
}

}  // namespace
}  // namespace thermomap::host
