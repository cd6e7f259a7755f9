// thermomap view: a finished map served live, to the project's page in a browser and to Foxglove
// or Lichtblick over the Foxglove WebSocket protocol.
#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/commands.hpp"
#include "cli/live_rig.hpp"
#include "core/error.hpp"
#include "core/trajectory.hpp"
#include "host/gis_export.hpp"
#include "host/live_server.hpp"
#include "host/snapshot.hpp"
#include "host/foxglove_messages.hpp"

namespace thermomap::host {
namespace {

struct ViewArgs {
  std::string map, serve, token;
  std::size_t maxClients = 8;
  double duration = 0;
};

unsigned long long ull(std::uint64_t v) { return static_cast<unsigned long long>(v); }

bool loopback(const std::string& address) { return address.rfind("127.", 0) == 0 || address == "::1" || address == "localhost"; }

}  // namespace

Command addViewCommand(CLI::App& app, const GlobalOptions&) {
  auto args = std::make_shared<ViewArgs>();
  Command c;
  c.app = app.add_subcommand("view", "Serve a finished map to a browser and to Foxglove (foxglove.websocket.v1)");
  CLI::App& s = *c.app;
  s.add_option("map", args->map, "map .ply (anomalies.json and trajectory.tum beside it are served too), or a run folder")
      ->required();
  s.add_option("--serve", args->serve, "[ADDR:]PORT to serve on (127.0.0.1 unless ADDR is given; PORT 0: any free one)")
      ->required();
  s.add_option("--serve-token", args->token, "require this token on every request (?token=T or Authorization: Bearer T)");
  s.add_option("--max-clients", args->maxClients, "WebSocket clients at most (the next is refused)")->capture_default_str();
  s.add_option("--duration", args->duration, "stop after this many seconds (default: at Ctrl-C or SIGTERM)");
  c.run = [args] {
    const ViewArgs& a = *args;
    LiveServerOptions o;
    parseServeAddress(a.serve, o);
    o.token = a.token;
    o.maxClients = a.maxClients;
    if (o.maxClients < 1) throw UsageError("--max-clients: at least 1");
    const GisMap map = readGisMap(a.map);
    const std::filesystem::path dir =
        std::filesystem::is_directory(a.map) ? std::filesystem::path(a.map) : std::filesystem::path(a.map).parent_path();
    std::optional<Trajectory> trajectory;
    if (std::filesystem::exists(dir / "trajectory.tum")) trajectory = Trajectory::readTum(dir / "trajectory.tum");
    if (!loopback(o.address))
      std::fprintf(stderr, "view: warning: serving on %s: anyone who reaches this address sees the map%s\n", o.address.c_str(),
                   o.token.empty() ? " (no --serve-token)" : "");
    InterruptGuard signals;
    LiveServer server(o, live::channels());
    const std::uint64_t stamp = 0;
    for (std::string& m : live::pointClouds(map.points, stamp, 200000)) server.publish(live::kMap, stamp, std::move(m), true);
    server.publish(live::kAnomalies, stamp, live::sceneUpdate(map.anomalies, stamp), true);
    if (trajectory) {
      server.publish(live::kTrajectory, stamp, live::posesInFrame(*trajectory, stamp), true);
      if (!trajectory->poses().empty())
        server.publish(live::kRig, stamp, live::frameTransform(trajectory->poses().back().T, stamp), true);
    }
    std::size_t withTemperature = 0;
    for (const MapPoint& p : map.points) withTemperature += std::isfinite(p.temperature);
    const nlohmann::json stats = {{"voxels", map.points.size()}, {"voxels_with_temperature", withTemperature},
                                  {"anomalies", map.anomalies.size()}, {"frames", nullptr}, {"frames_per_second", nullptr},
                                  {"coverage", thermalCoverage(map.points)}, {"finished", true}};
    server.publish(live::kStats, stamp, stats.dump(), true);
    std::fprintf(stderr, "view: %zu voxels, %zu anomalies at http://%s:%u/ (foxglove.websocket.v1 at ws://%s:%u/)\n", map.points.size(),
                map.anomalies.size(), o.address.c_str(), unsigned(server.port()), o.address.c_str(), unsigned(server.port()));
    std::fflush(stderr);
    const auto start = std::chrono::steady_clock::now();
    while (!InterruptGuard::interrupted() &&
           (a.duration <= 0 || std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < a.duration))
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const LiveServerCounters n = server.counters();
    std::printf("view: %llu connections, %llu refused, %llu unauthorized, %llu not found, %llu ignored client messages, "
                "%llu messages sent, %llu dropped\n",
                ull(n.connections), ull(n.refused), ull(n.unauthorized), ull(n.notFound), ull(n.ignoredClientMessages),
                ull(n.sent), ull(n.dropped));
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
