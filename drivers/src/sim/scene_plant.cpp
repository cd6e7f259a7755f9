// The process-plant scene: a three-level pipe rack with insulated and bare lines and a cable
// tray, two tanks on a concrete plinth, a row of pumps with motors, valves, a control building
// with a mono-pitch roof and walls warm from the heating inside, and a platform reached by a
// stair. The walking ellipse goes round the plant, facing its middle.
#include <array>
#include <cmath>
#include <optional>

#include "sim/generated_scenes.hpp"
#include "sim/scene_builder.hpp"
#include "sim/site_materials.hpp"

namespace thermomap::drivers::sim {
namespace {

using Eigen::Vector3d;

// Pipe rack: columns at these x on two rows, beam tops of its three levels.
constexpr std::array<double, 5> kRackX = {-6, -3, 0, 3, 6};
constexpr double kRackSouth = 0.5, kRackNorth = 3.5;
constexpr std::array<double, 3> kLevelTop = {2.6, 4.0, 5.4};
constexpr double kPipeWest = -7, kPipeEast = 7;
constexpr std::array<double, 4> kPumpX = {-3, -0.5, 2, 4.5};
constexpr double kPumpY = -4.5, kPumpAxisZ = 0.62;
constexpr double kPlinthTop = 1.2;  // the tanks' ring foundation

class PlantBuilder {
 public:
  explicit PlantBuilder(SceneSetup& s) : s_(s), m_(addSiteMaterials(s.scene)) {}

  void build() {
    ground();
    rack();
    pipes();
    cableTray();
    tanks();
    for (double x : kPumpX) pump(x);
    controlBuilding();
    platform();
    anomalies();
  }

 private:
  int box(Vector3d lo, Vector3d hi, int material, double cell = 0.1, double hotDelta = 0) {
    return s_.scene.addBox(makeBox(lo, hi, material, cell, hotDelta));
  }
  int cylinder(Vector3d a, Vector3d b, double radius, int material, std::optional<std::array<double, 2>> fluid = {},
               double coupling = 1.0, double hotDelta = 0) {
    Cylinder c;
    c.a = a;
    c.b = b;
    c.radius = radius;
    c.material = material;
    c.cell = radius <= 0.1 ? 0.05 : 0.1;  // a few vertices round even the thinnest line
    c.hotDelta = hotDelta;
    c.fluidTemperature = fluid;
    c.coupling = coupling;
    return s_.scene.addCylinder(c);
  }
  // A pipe along x lying on level `level` of the rack at y.
  void rackPipe(int level, double y, double radius, int material, std::optional<std::array<double, 2>> fluid = {},
                double coupling = 1.0) {
    const double z = kLevelTop[static_cast<std::size_t>(level)] + radius;
    cylinder({kPipeWest, y, z}, {kPipeEast, y, z}, radius, material, fluid, coupling);
  }
  // A valve body round a pipe along x, with its stem and hand wheel on top.
  void valve(Vector3d centre, double pipeRadius) {
    const double h = pipeRadius + 0.05;
    box(centre - Vector3d(0.12, h, h), centre + Vector3d(0.12, h, h), m_.greySteel, 0.05);
    const Vector3d top = centre + Vector3d(0, 0, h);
    cylinder(top, top + Vector3d(0, 0, 0.22), 0.02, m_.greySteel);
    cylinder(top + Vector3d(0, 0, 0.22), top + Vector3d(0, 0, 0.25), 0.14, m_.greySteel);
  }

  void ground() {
    box({-22, -16, -0.3}, {22, 16, 0}, m_.pad, 0.2);
    box({-110, -110, -0.31}, {110, 110, -0.01}, m_.asphalt, 2.0);
  }

  void rack() {
    for (double x : kRackX) {
      for (double y : {kRackSouth, kRackNorth}) box({x - 0.125, y - 0.125, 0}, {x + 0.125, y + 0.125, 5.6}, m_.yellowSteel);
      for (double top : kLevelTop) box({x - 0.1, kRackSouth - 0.125, top - 0.2}, {x + 0.1, kRackNorth + 0.125, top}, m_.yellowSteel);
    }
    for (double y : {kRackSouth, kRackNorth}) box({-6.125, y - 0.1, 5.4}, {6.125, y + 0.1, 5.6}, m_.yellowSteel);
  }

  // Three lines a level: insulated hot lines (a few hundredths of the fluid's excess reach the
  // cladding), bare painted cooling-water lines, and bare galvanised or stainless lines.
  void pipes() {
    rackPipe(0, 1.2, 0.25, m_.cladding, std::array<double, 2>{165, 160}, 0.02);  // steam
    rackPipe(0, 2.1, 0.075, m_.greySteel, std::array<double, 2>{20, 21}, 0.5);   // cooling water
    rackPipe(0, 2.9, 0.15, m_.galvanised);
    rackPipe(1, 1.45, 0.3, m_.cladding, std::array<double, 2>{180, 175}, 0.015);  // hot oil
    rackPipe(1, 2.3, 0.05, m_.greySteel);
    rackPipe(1, 3.0, 0.1, m_.stainless);
    rackPipe(2, 1.3, 0.2, m_.cladding, std::array<double, 2>{120, 118}, 0.02);  // condensate return
    rackPipe(2, 2.2, 0.125, m_.greySteel, std::array<double, 2>{22, 22}, 0.5);
    rackPipe(2, 3.0, 0.08, m_.greySteel);
    valve({-1.5, 2.1, kLevelTop[0] + 0.075}, 0.075);
    valve({4.5, 2.2, kLevelTop[2] + 0.125}, 0.125);
    // The steam line's drip leg down to its trap, and the trap's outlet to the drain.
    cylinder({4.2, 1.2, 0.95}, {4.2, 1.2, kLevelTop[0] + 0.02}, 0.05, m_.greySteel);
    box({4.1, 1.1, 0.75}, {4.3, 1.3, 0.95}, m_.greySteel, 0.05);
    cylinder({4.3, 1.2, 0.85}, {4.9, 1.2, 0.85}, 0.025, m_.greySteel);
    cylinder({4.9, 1.2, 0.1}, {4.9, 1.2, 0.875}, 0.025, m_.greySteel);
  }

  // A galvanised ladder tray on brackets off the rack's south columns, with its cables.
  void cableTray() {
    for (double x : {-3.0, 0.0, 3.0, 6.0}) box({x - 0.05, -0.25, 3.05}, {x + 0.05, kRackSouth - 0.125, 3.15}, m_.yellowSteel);
    box({-3.2, -0.2, 3.15}, {6.2, 0.3, 3.25}, m_.galvanised, 0.05);
    box({-3.2, -0.12, 3.25}, {6.2, 0.22, 3.32}, m_.cable, 0.05);
  }

  void tanks() {
    box({7.5, -3.8, 0}, {11, 3.2, kPlinthTop}, m_.concrete);
    Cylinder t;
    t.radius = 1.4;
    t.material = m_.tankPaint;
    t.cell = 0.15;
    t.a = {9.25, 1.4, kPlinthTop};
    t.b = {9.25, 1.4, kPlinthTop + 7.0};
    s_.scene.addCylinder(t);
    t.a = {9.25, -2.0, kPlinthTop};
    t.b = {9.25, -2.0, kPlinthTop + 5.5};
    s_.scene.addCylinder(t);
  }

  // An end-suction pump on its plinth: casing, bearing housing, coupling guard, motor (warm from
  // running, a uniform 2 K), suction and discharge with a valve.
  void pump(double x) {
    const double y = kPumpY, z = kPumpAxisZ;
    box({x - 0.9, y - 0.4, 0}, {x + 0.9, y + 0.4, 0.25}, m_.concrete, 0.05);
    box({x - 0.85, y - 0.3, 0.25}, {x + 0.85, y + 0.3, 0.3}, m_.greySteel, 0.05);
    box({x - 0.65, y - 0.15, 0.3}, {x - 0.4, y + 0.15, 0.4}, m_.greySteel, 0.05);
    cylinder({x - 0.75, y, z}, {x - 0.32, y, z}, 0.28, m_.greySteel);
    cylinder({x - 0.32, y, z}, {x - 0.1, y, z}, 0.13, m_.greySteel);
    box({x - 0.1, y - 0.12, 0.48}, {x + 0.12, y + 0.12, 0.76}, m_.yellowSteel, 0.05);
    box({x + 0.2, y - 0.2, 0.3}, {x + 0.75, y + 0.2, 0.4}, m_.motorPaint, 0.05);
    cylinder({x + 0.12, y, z}, {x + 0.82, y, z}, 0.25, m_.motorPaint, {}, 1.0, 2.0);
    box({x + 0.35, y - 0.1, 0.85}, {x + 0.55, y + 0.1, 0.98}, m_.motorPaint, 0.05);
    cylinder({x - 1.3, y, z}, {x - 0.75, y, z}, 0.09, m_.greySteel);
    cylinder({x - 0.55, y, 0.88}, {x - 0.55, y, 1.7}, 0.07, m_.greySteel);
    box({x - 0.66, y - 0.11, 1.15}, {x - 0.44, y + 0.11, 1.4}, m_.greySteel, 0.05);
  }

  // Walls heated from inside (a uniform 4 K above what the weather makes of them: apparent hot
  // but no anomaly), a roof falling to the west with eaves 0.3 m out, a steel door and windows
  // as warm as the walls.
  void controlBuilding() {
    constexpr double kHeated = 4.0;
    box({-11.2, -2.5, 0}, {-8.0, 2.5, 3.2}, m_.render, 0.1, kHeated);
    Prism roof;
    roof.material = m_.roofing;
    roof.profile = {Vector3d(-11.5, -2.8, 3.2), Vector3d(-7.7, -2.8, 3.2), Vector3d(-7.7, -2.8, 3.85)};
    roof.extrusion = {0, 5.6, 0};
    s_.scene.addPrism(roof);
    box({-10.0, -2.52, 0}, {-9.1, -2.5, 2.1}, m_.greySteel, 0.05, kHeated);
    box({-8.0, -1.5, 1.0}, {-7.98, -0.5, 2.2}, m_.glass, 0.05, kHeated);
    box({-10.9, 2.5, 1.1}, {-9.9, 2.52, 2.2}, m_.glass, 0.05, kHeated);
  }

  // A grating platform at 3 m beside the rack, railed on three sides, and the stair up to it
  // from the south: 15 steps of 0.2 m rise and 0.28 m going, each a block down to the ground.
  void platform() {
    box({-6.8, -2.4, 2.85}, {-4.3, -0.4, 3.0}, m_.yellowSteel);
    for (double x : {-6.74, -4.36})
      for (double y : {-2.34, -0.46}) box({x - 0.06, y - 0.06, 0}, {x + 0.06, y + 0.06, 2.85}, m_.yellowSteel, 0.05);
    box({-6.8, -0.45, 3.95}, {-4.3, -0.4, 4.0}, m_.yellowSteel, 0.05);
    box({-6.8, -2.4, 3.95}, {-6.75, -0.45, 4.0}, m_.yellowSteel, 0.05);
    box({-4.35, -2.4, 3.95}, {-4.3, -0.45, 4.0}, m_.yellowSteel, 0.05);
    for (double x : {-6.775, -4.325})
      for (double y : {-2.375, -0.425}) box({x - 0.025, y - 0.025, 3.0}, {x + 0.025, y + 0.025, 3.95}, m_.yellowSteel, 0.05);
    for (int i = 1; i <= 15; ++i)
      box({-6.3, -6.6 + (i - 1) * 0.28, 0.2 * (i - 1)}, {-5.3, -2.4, 0.2 * i}, m_.yellowSteel);
  }

  // The faults inspectors report, with deltas inside the ranges of docs/configuration.md.
  void anomalies() {
    hotPipe(s_, 1, "missing insulation", {0.9, 1.2, kLevelTop[0] + 0.25}, {2.1, 1.2, kLevelTop[0] + 0.25}, 0.25, 30.0);
    const double bearingX = kPumpX[1] - 0.21;
    hotSpot(s_, 2, "overheating pump bearing", {bearingX, kPumpY - 0.13, kPumpAxisZ}, {0, -1, 0}, 0.15, 18.0, 0.1);
    hotBox(s_, 3, "hot cable-tray joint", {2.2, -0.24, 3.12}, {2.5, 0.34, 3.36}, m_.greySteel, 22.0);
    hotSpot(s_, 4, "leaking steam trap", {4.2, 1.1, 0.9}, {0, -1, 0}, 0.25, 28.0, 0.12);
    dampZone(s_, 5, {-11.2, 0.8, 2.5}, {-1, 0, 0}, 0.5, -3.5);
    s_.anomalies.back().label = "damp under the roof edge";
    crack(s_, 6, {{11, -0.5, 0.35}, {11, -0.2, 0.7}, {11, -0.35, 1.05}}, {1, 0, 0}, -0.9);
    for (std::size_t i = s_.anomalies.size() - 2; i < s_.anomalies.size(); ++i) s_.anomalies[i].label = "plinth crack";
  }

  SceneSetup& s_;
  SiteMaterials m_;
};

}  // namespace

SceneSetup plantScene() {
  SceneSetup s;
  s.name = "plant";
  PlantBuilder(s).build();
  s.walk.centre = {0, 0};
  s.walk.semiX = 14;
  s.walk.semiY = 9.5;
  s.walk.lookAt = {0, 0, 2.0};
  s.walk.phase = -M_PI / 2;
  s.walk.route = plantRoute();
  s.scene.finalize();
  return s;
}

}  // namespace thermomap::drivers::sim
