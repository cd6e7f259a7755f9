#include "drivers/sim/route_trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "motion_math.hpp"

namespace thermomap::drivers::sim {
namespace {

enum Channel { X, Y, Z, Yaw, Pitch, Gait };
constexpr int kN = RouteTrajectory::kChannels;

struct Knot {
  double time = 0;
  std::array<double, kN> value{}, rate{}, accel{};
};

// One knot per waypoint and one more at the end of each hold; the last waypoint is snapped
// onto the first's pose (yaw plus the loop's whole turns), which validateRoute allows within
// 1 mm and 0.01 deg, so the loop closes exactly.
std::vector<Knot> knotsOf(std::vector<RouteWaypoint> route, double& turnPerLap) {
  const RouteWaypoint& first = route.front();
  RouteWaypoint& last = route.back();
  const double turns = std::round((last.yawDeg - first.yawDeg) / 360);
  last.position = first.position;
  last.pitchDeg = first.pitchDeg;
  last.yawDeg = first.yawDeg + 360 * turns;
  turnPerLap = turns * kTwoPi;
  std::vector<Knot> knots;
  for (const RouteWaypoint& w : route) {
    Knot k;
    k.time = w.time;
    k.value = {w.position.x(), w.position.y(), w.position.z(), w.yawDeg * kDeg, -w.pitchDeg * kDeg, 1};
    knots.push_back(k);
    if (w.hold > 0) {
      k.time += w.hold;
      knots.push_back(k);
    }
  }
  return knots;
}

bool samePosition(const Knot& a, const Knot& b) {
  return std::abs(a.value[X] - b.value[X]) + std::abs(a.value[Y] - b.value[Y]) + std::abs(a.value[Z] - b.value[Z]) < 1e-9;
}

// Rate and acceleration at `c` between `p` and `n`. Position: those of the parabola through the
// three (exact on uniform motion and constant acceleration), zero at a stop. Yaw and pitch:
// the weighted harmonic mean of the two slopes (monotone, as PCHIP), zero at a turning point or
// a plateau, with zero acceleration, so a burst between two rests is an exact smoothstep.
void knotDerivatives(const Knot& p, Knot& c, const Knot& n, bool stop) {
  const double h0 = c.time - p.time, h1 = n.time - c.time;
  for (int k = 0; k < kN; ++k) {
    c.rate[k] = c.accel[k] = 0;
    const double s0 = (c.value[k] - p.value[k]) / h0, s1 = (n.value[k] - c.value[k]) / h1;
    if (k <= Z && !stop) {
      c.rate[k] = (h1 * s0 + h0 * s1) / (h0 + h1);
      c.accel[k] = 2 * (s1 - s0) / (h0 + h1);
    } else if ((k == Yaw || k == Pitch) && s0 * s1 > 0) {
      const double w0 = 2 * h1 + h0, w1 = h1 + 2 * h0;
      c.rate[k] = (w0 + w1) / (w0 / s0 + w1 / s1);
    }
  }
  c.value[Gait] = stop ? 0 : 1;
}

// Knot i's neighbours on the loop: the knot before the first is the one before the last, a
// period earlier (and a lap's turn less).
Knot shifted(Knot k, double dt, double dyaw) {
  k.time += dt;
  k.value[Yaw] += dyaw;
  return k;
}

std::array<double, 6> quintic(double p0, double v0, double a0, double p1, double v1, double a1, double h) {
  const double c0 = p0, c1 = v0 * h, c2 = 0.5 * a0 * h * h;
  const double P = p1 - c0 - c1 - c2, V = v1 * h - c1 - 2 * c2, A = a1 * h * h - 2 * c2;
  return {c0, c1, c2, 10 * P - 4 * V + 0.5 * A, -15 * P + 7 * V - A, 6 * P - 3 * V + 0.5 * A};
}

Jet evaluate(const std::array<double, 6>& c, double s, double h) {
  double f = c[5], d = 5 * c[5], dd = 20 * c[5];
  for (int k = 4; k >= 0; --k) f = f * s + c[static_cast<std::size_t>(k)];
  for (int k = 4; k >= 1; --k) d = d * s + k * c[static_cast<std::size_t>(k)];
  for (int k = 4; k >= 2; --k) dd = dd * s + k * (k - 1) * c[static_cast<std::size_t>(k)];
  return {f, d / h, dd / (h * h)};
}

}  // namespace

RouteTrajectory::RouteTrajectory(const std::vector<RouteWaypoint>& route) {
  validateRoute(route, "route");
  std::vector<Knot> knots = knotsOf(route, turnPerLap_);
  const std::size_t m = knots.size();
  period_ = knots.back().time;
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const Knot prev = i == 0 ? shifted(knots[m - 2], -period_, -turnPerLap_) : knots[i - 1];
    const Knot& next = knots[i + 1];
    const bool stop = samePosition(prev, knots[i]) || samePosition(knots[i], next);
    knotDerivatives(prev, knots[i], next, stop);
  }
  knots[m - 1] = shifted(knots[0], period_, turnPerLap_);
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const Knot &a = knots[i], &b = knots[i + 1];
    Segment seg;
    seg.t0 = a.time;
    seg.h = b.time - a.time;
    for (std::size_t k = 0; k < kN; ++k)
      seg.c[k] = quintic(a.value[k], a.rate[k], a.accel[k], b.value[k], b.rate[k], b.accel[k], seg.h);
    segments_.push_back(seg);
  }
}

TrajectoryState RouteTrajectory::at(double t) const {
  const double lap = std::floor(t / period_);
  const double u = t - lap * period_;
  auto it = std::upper_bound(segments_.begin(), segments_.end(), u, [](double x, const Segment& s) { return x < s.t0; });
  const Segment& seg = it == segments_.begin() ? segments_.front() : *std::prev(it);
  const double s = std::clamp((u - seg.t0) / seg.h, 0.0, 1.0);
  std::array<Jet, kN> c;
  for (std::size_t k = 0; k < kN; ++k) c[k] = evaluate(seg.c[k], s, seg.h);

  // Overlays at a whole number of cycles per lap, so every lap is the same.
  const auto wave = [&](double amplitude, double hz, double phase) {
    const double cycles = std::max(1.0, std::round(hz * period_));
    return Wave{amplitude, kTwoPi * cycles / period_, phase}.jet(u);
  };
  const Jet& g = c[Gait];
  // Gait (as the walk's): bob at the step frequency, sway at half of it, pitch and roll rocking.
  const Jet x = c[X] + g * wave(0.015, 0.9, 0) + wave(5e-4, 4.1, 0.2);
  const Jet y = c[Y] + g * wave(0.015, 0.9, 1.9) + wave(5e-4, 5.7, 1.0);
  const Jet z = c[Z] + g * wave(0.025, 1.8, 0) + wave(5e-4, 6.9, 2.4);
  // Hand: a slow wander and a tremor of a few tenths of a degree, walking or not.
  const Jet yaw = c[Yaw] + wave(2 * kDeg, 0.35, 0.3) + wave(0.3 * kDeg, 5.3, 0.9);
  const Jet pitch = c[Pitch] + g * wave(3 * kDeg, 1.8, 0.4) + wave(1.5 * kDeg, 0.27, 1.3) + wave(0.3 * kDeg, 6.1, 0.5);
  const Jet roll = g * wave(3 * kDeg, 0.9, 1.1) + wave(0.4 * kDeg, 4.7, 2.1);
  return eulerState({x.f, y.f, z.f}, {x.d, y.d, z.d}, {x.dd, y.dd, z.dd}, yaw.f + lap * turnPerLap_, yaw.d, pitch.f, pitch.d,
                    roll.f, roll.d);
}

}  // namespace thermomap::drivers::sim
