// The plant's handheld loop (route.hpp): from the south of the walking ellipse west to the
// stair, up to the platform to look at the pipe rack (tilted up, glances both ways), a turn in
// place and down again, round the plant with stops at the control building, the rack's north
// side and the tanks, into the aisle between the pumps and the rack looking up at the pipes,
// and back to the start, where it stands until the loop has lasted 180 s.
#include <algorithm>
#include <cmath>
#include <functional>

#include "sim/generated_scenes.hpp"

namespace thermomap::drivers::sim {
namespace {

using Eigen::Vector3d;

constexpr double kPi = M_PI;
constexpr double kHeight = 1.4;             // IMU above the floor walked on, m
constexpr double kSemiX = 14, kSemiY = 9.5;  // the scene's walking ellipse
constexpr double kPace = 1.0;               // m/s walking
constexpr double kStairPace = 0.55;         // m/s along the stair's run
constexpr double kEase = 0.6;               // m walked at half pace out of and into a stop
constexpr double kPiece = 1.0;              // m between waypoints while walking
constexpr double kBasePitch = 5;            // deg up
constexpr double kPeriod = 180;             // s

double wrapDeg(double a) { return a - 360 * std::round(a / 360); }
Vector3d ellipse(double phiDeg) {
  const double phi = phiDeg * kPi / 180;
  return {kSemiX * std::cos(phi), kSemiY * std::sin(phi), kHeight};
}
// Heading from p toward the plant's middle, deg.
double towardMiddle(const Vector3d& p) { return std::atan2(-p.y(), -p.x()) * 180 / kPi; }

class RouteBuilder {
 public:
  RouteBuilder(const Vector3d& start, double yawDeg) { route_.push_back({0, start, yawDeg, kBasePitch, 0}); }

  const RouteWaypoint& last() const { return route_.back(); }

  // Walks the polyline from the current position (its first point) at `pace`, starting and
  // ending at rest, facing yaw(p) at each waypoint with the given pitch.
  void walk(const std::vector<Vector3d>& polyline, double pace, const std::function<double(const Vector3d&)>& yaw,
            double pitch = kBasePitch) {
    std::vector<double> along{0};
    for (std::size_t i = 1; i < polyline.size(); ++i) along.push_back(along.back() + (polyline[i] - polyline[i - 1]).norm());
    const double length = along.back();
    const double ease = std::min(kEase, length / 4);
    const int n = std::max(1, static_cast<int>(std::ceil((length - 2 * ease) / kPiece)));
    std::vector<double> marks{ease};
    for (int k = 1; k <= n; ++k) marks.push_back(ease + (length - 2 * ease) * k / n);
    marks.push_back(length);
    double previous = 0;
    for (std::size_t k = 0; k < marks.size(); ++k) {
      const double s = marks[k];
      const double speed = (k == 0 || k + 1 == marks.size()) ? 0.5 * pace : pace;
      const Vector3d p = pointAt(polyline, along, s);
      add(p, yaw(p), pitch, (s - previous) / speed);
      previous = s;
    }
  }
  // Turns in place by dYaw (deg) to `pitch` in `time` s.
  void turn(double dYaw, double pitch, double time) {
    const RouteWaypoint here = last();
    route_.push_back({t_ + time, here.position, here.yawDeg + dYaw, pitch, 0});
    t_ += time;
  }
  void hold(double seconds) {
    route_.back().hold += seconds;
    t_ += seconds;
  }
  // A quick look aside and back: dYaw in `time`, a moment held, back in `time`.
  void glance(double dYaw, double time) {
    turn(dYaw, last().pitchDeg, time);
    hold(0.4);
    turn(-dYaw, last().pitchDeg, time);
  }
  // Walks to the first waypoint and stands there until the period is full.
  std::vector<RouteWaypoint> close(const std::vector<Vector3d>& polyline) {
    walk(polyline, kPace, towardMiddle);
    const RouteWaypoint& first = route_.front();
    RouteWaypoint& end = route_.back();
    end.position = first.position;
    end.pitchDeg = first.pitchDeg;
    end.yawDeg = first.yawDeg + 360 * std::round((end.yawDeg - first.yawDeg) / 360);
    end.hold = kPeriod - end.time;
    return route_;
  }

 private:
  void add(const Vector3d& p, double yawDeg, double pitch, double dt) {
    t_ += dt;
    route_.push_back({t_, p, last().yawDeg + wrapDeg(yawDeg - last().yawDeg), pitch, 0});
  }
  static Vector3d pointAt(const std::vector<Vector3d>& polyline, const std::vector<double>& along, double s) {
    const auto it = std::lower_bound(along.begin(), along.end(), s);
    if (it == along.begin()) return polyline.front();
    if (it == along.end()) return polyline.back();
    const std::size_t i = static_cast<std::size_t>(it - along.begin());
    const double f = (s - along[i - 1]) / (along[i] - along[i - 1]);
    return polyline[i - 1] + f * (polyline[i] - polyline[i - 1]);
  }

  std::vector<RouteWaypoint> route_;
  double t_ = 0;
};

// Points on the ellipse from fromDeg to toDeg (either way round), 3 deg apart.
std::vector<Vector3d> arc(double fromDeg, double toDeg) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(toDeg - fromDeg) / 3)));
  std::vector<Vector3d> out;
  for (int k = 0; k <= n; ++k) out.push_back(ellipse(fromDeg + (toDeg - fromDeg) * k / n));
  return out;
}

// The stair (scene_plant.cpp: x -6.3..-5.3, foot at y -6.6, 15 steps of 0.2 m up to the
// platform's 3 m at y -2.4): the IMU 1.4 m over the middle of each tread on the way.
std::vector<Vector3d> stairUp() {
  std::vector<Vector3d> out;
  for (double y : {-7.4, -6.6, -5.5, -4.4, -3.3, -2.5}) {
    const double floor = std::clamp((y + 6.6 + 0.14) / 0.28 * 0.2, 0.0, 3.0);
    out.push_back({-5.8, y, kHeight + (y <= -6.6 ? 0.1 * (y + 7.4) / 0.8 : floor)});
  }
  return out;
}

}  // namespace

std::vector<RouteWaypoint> plantRoute() {
  const auto facing = [](double yaw) { return [yaw](const Vector3d&) { return yaw; }; };
  RouteBuilder b(ellipse(-90), towardMiddle(ellipse(-90)));
  // West along the ellipse to below the stair, then to its foot.
  std::vector<Vector3d> toStair = arc(-90, -114);
  toStair.push_back({-5.8, -7.4, kHeight});
  b.walk(toStair, kPace, towardMiddle);
  // Up, across the platform, and the look at the rack.
  std::vector<Vector3d> up = stairUp();
  up.push_back({-5.55, -1.5, kHeight + 3.0});
  b.walk(up, kStairPace, facing(90));
  b.hold(1.0);
  b.turn(0, 25, 1.2);
  b.hold(3.0);
  b.glance(45, 0.5);
  b.glance(-45, 0.5);
  b.turn(0, kBasePitch, 1.0);
  b.turn(180, kBasePitch, 2.0);
  b.hold(0.5);
  // Down again and on round the west end.
  std::vector<Vector3d> down{{-5.55, -1.5, kHeight + 3.0}};
  const std::vector<Vector3d> stair = stairUp();
  down.insert(down.end(), stair.rbegin(), stair.rend());
  b.walk(down, kStairPace, facing(270));
  b.turn(wrapDeg(towardMiddle(down.back()) - 270), kBasePitch, 1.8);
  std::vector<Vector3d> west{down.back()};
  for (const Vector3d& p : arc(-120, -180)) west.push_back(p);
  b.walk(west, kPace, towardMiddle);
  b.turn(0, 20, 1.0);  // the control building's west wall, under the eaves
  b.hold(2.0);
  b.turn(0, kBasePitch, 1.0);
  b.walk(arc(-180, -270), kPace, towardMiddle);
  b.turn(-90, kBasePitch, 1.0);  // along the rack's north side, and back
  b.hold(1.5);
  b.turn(90, kBasePitch, 1.0);
  b.walk(arc(-270, -360), kPace, towardMiddle);
  b.turn(0, 35, 1.0);  // up the tanks
  b.hold(2.0);
  b.turn(0, kBasePitch, 1.0);
  // Into the aisle between the pumps and the rack, looking up at the pipes, and out again.
  std::vector<Vector3d> aisle = arc(-360, -420);
  for (const Vector3d& p : {Vector3d(6.5, -6.0, kHeight), Vector3d(6.5, -2.2, kHeight)}) aisle.push_back(p);
  b.walk(aisle, kPace, towardMiddle);
  b.turn(0, 20, 1.0);
  b.walk({{6.5, -2.2, kHeight}, {-2.8, -2.2, kHeight}}, kPace, facing(120), 20);
  b.hold(1.0);
  b.turn(-60, 20, 1.2);
  b.walk({{-2.8, -2.2, kHeight}, {6.5, -2.2, kHeight}}, kPace, facing(60), 20);
  b.turn(0, kBasePitch, 1.0);
  std::vector<Vector3d> out{{6.5, -2.2, kHeight}, {6.5, -6.0, kHeight}};
  for (const Vector3d& p : arc(-60, -90)) out.push_back(p);
  return b.close(out);
}

}  // namespace thermomap::drivers::sim
