// The simulated rig's motions: the closed-form derivatives against numerical ones, the handheld
// route's rates (yaw bursts, tilts, stops), its loop closure and C2 continuity at every
// waypoint, a route with a stair from scene YAML, and bad routes as errors naming the field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "drivers/sim/route_trajectory.hpp"
#include "drivers/sim/simulator.hpp"
#include "sim_fixture.hpp"

using namespace thermomap;
using namespace thermomap::drivers::sim;

namespace {

constexpr double kRad = 180 / M_PI;

WalkPlan plazaPlan() { return buildScene("plaza").walk; }

// Angular velocity in the body frame from R(t - h) and R(t + h).
Eigen::Vector3d numericOmega(const Trajectory& tr, double t, double h) {
  const Eigen::Matrix3d R0 = tr.at(t - h).T_S_I.linear(), R1 = tr.at(t + h).T_S_I.linear();
  const Eigen::AngleAxisd d(R0.transpose() * R1);
  return d.axis() * d.angle() / (2 * h);
}

// The worst mismatch between the closed form and central differences over [t0, t1].
struct Mismatch {
  double velocity = 0, acceleration = 0, omega = 0;
};
Mismatch derivativeMismatch(const Trajectory& tr, double t0, double t1, double step) {
  const double h = 4e-6;  // truncation (h^2 times the tremor's higher derivatives) well below the bounds
  Mismatch m;
  for (double t = t0; t < t1; t += step) {
    const TrajectoryState s = tr.at(t), a = tr.at(t - h), b = tr.at(t + h);
    m.velocity = std::max(m.velocity, ((b.T_S_I.translation() - a.T_S_I.translation()) / (2 * h) - s.velocity).norm());
    m.acceleration = std::max(m.acceleration, ((b.velocity - a.velocity) / (2 * h) - s.acceleration).norm());
    m.omega = std::max(m.omega, (numericOmega(tr, t, h) - s.omega).norm());
  }
  return m;
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return Eigen::AngleAxisd(a.transpose() * b).angle(); }

// Yaw rate in the scene frame (about gravity) and the forward axis' elevation, in degrees.
double yawRateDeg(const TrajectoryState& s) { return (s.T_S_I.linear() * s.omega).z() * kRad; }
double elevationDeg(const TrajectoryState& s) { return std::asin(s.T_S_I.linear()(2, 0)) * kRad; }

std::string errorOf(const std::string& yaml) {
  try {
    parseSceneYaml(yaml, "s.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kSceneHead = "materials: [{name: c}]\nboxes: [{min: [-5, -5, -1], max: [5, 5, 0], material: c}]\n";

}  // namespace

TEST(SimMotion, DerivativesAreExact) {
  const WalkPlan plan = plazaPlan();
  const RouteTrajectory handheld(handheldRoute(plan));
  const Mismatch m = derivativeMismatch(handheld, 0, handheld.period(), 0.0137);
  EXPECT_LT(m.velocity, 1e-6);
  EXPECT_LT(m.acceleration, 2e-5);
  EXPECT_LT(m.omega, 1e-6);
  // Through the static start's ramp as well, for both motions.
  for (Motion motion : {Motion::Walk, Motion::Handheld}) {
    const auto tr = makeTrajectory(plan, motion, 2.0, 1.5);
    const Mismatch w = derivativeMismatch(*tr, 1.5, 12, 0.0071);
    EXPECT_LT(w.velocity, 1e-6) << motionName(motion);
    EXPECT_LT(w.acceleration, 2e-5) << motionName(motion);
    EXPECT_LT(w.omega, 1e-6) << motionName(motion);
  }
}

TEST(SimMotion, HandheldHasOperatorRates) {
  const RouteTrajectory handheld(handheldRoute(plazaPlan()));
  double peakYaw = 0, minElevation = 90, maxElevation = -90, distance = 0, stopped = 0;
  const double dt = 1e-3;
  for (double t = 0; t < handheld.period(); t += dt) {
    const TrajectoryState s = handheld.at(t);
    peakYaw = std::max(peakYaw, std::abs(yawRateDeg(s)));
    minElevation = std::min(minElevation, elevationDeg(s));
    maxElevation = std::max(maxElevation, elevationDeg(s));
    distance += s.velocity.norm() * dt;
    if (s.velocity.norm() < 0.03) stopped += dt;  // standing: only the hand's tremor moves it
  }
  EXPECT_GT(peakYaw, 170);
  EXPECT_LT(peakYaw, 195);
  EXPECT_GT(maxElevation, 33);  // tilted up to look at the roof
  EXPECT_LT(maxElevation, 45);
  EXPECT_LT(minElevation, 2);   // 5 deg up, rocked by the gait and the hand
  EXPECT_GT(stopped, 8);        // stops, turns in place, the tilt and the closing stop
  EXPECT_NEAR(distance, 46, 3);  // the ellipse's perimeter (10 x 4 m semi-axes), walked once
  EXPECT_EQ(handheld.period(), 60);
  // The walk stays smooth: well below the handheld bursts.
  const WalkTrajectory walk(plazaPlan());
  double walkPeak = 0;
  for (double t = 0; t < 60; t += dt) walkPeak = std::max(walkPeak, std::abs(yawRateDeg(walk.at(t))));
  EXPECT_LT(walkPeak, 110);
}

TEST(SimMotion, HandheldLoopClosesAndIsC2AtEveryWaypoint) {
  const std::vector<RouteWaypoint> route = handheldRoute(plazaPlan());
  const RouteTrajectory handheld(route);
  const double T = handheld.period();
  // A lap later: the same pose and derivatives.
  for (double t : {0.0, 7.3, T - 1e-3}) {
    const TrajectoryState a = handheld.at(t), b = handheld.at(t + T), c = handheld.at(t + 3 * T);
    EXPECT_LT((a.T_S_I.translation() - b.T_S_I.translation()).norm(), 1e-9) << t;
    EXPECT_LT(rotationAngle(a.T_S_I.linear(), c.T_S_I.linear()), 1e-9) << t;
    EXPECT_LT((a.velocity - c.velocity).norm() + (a.acceleration - c.acceleration).norm() + (a.omega - c.omega).norm(), 1e-8);
  }
  EXPECT_LT((handheld.at(T).T_S_I.translation() - route.front().position).norm(), 2e-3);  // hand tremor only
  // Every waypoint (and each hold's end, and the wrap): no jump in position, velocity, acceleration, rate.
  std::vector<double> knots{T};
  for (const RouteWaypoint& w : route) knots.insert(knots.end(), {w.time, w.time + w.hold});
  const double e = 1e-7;
  for (double t : knots) {
    const TrajectoryState a = handheld.at(t - e), b = handheld.at(t + e);
    EXPECT_LT((a.T_S_I.translation() - b.T_S_I.translation()).norm(), 1e-6) << t;
    EXPECT_LT((a.velocity - b.velocity).norm(), 1e-5) << t;
    EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-4) << t;
    EXPECT_LT((a.omega - b.omega).norm(), 1e-4) << t;
  }
}

TEST(SimMotion, HandheldSequenceEndsAtRestWhereItStarted) {
  SimOptions o = test::noiseFreeOptions("plaza", LidarModel::Avia, 60.0);
  o.staticStart = 2.0;
  o.motion = Motion::Handheld;
  const Simulator sim(o);
  EXPECT_LT(sim.T_W_I(60).translation().norm(), 3e-3);
  EXPECT_LT(sim.velocityW(60).norm(), 0.03);
  double peakGyro = 0;
  for (const ImuSample& s : sim.imu()) peakGyro = std::max(peakGyro, s.gyro.norm() * kRad);
  EXPECT_GT(peakGyro, 170);
  // The walk is as before: the default motion.
  EXPECT_EQ(SimOptions{}.motion, Motion::Walk);
}

TEST(SimMotion, SceneRouteWithAStair) {
  // Up a 3 m stair in 6 s, a turn in place at the top, and back down.
  const std::string yaml = std::string(kSceneHead) +
                           "walk:\n  route:\n"
                           "    - {t: 0, position: [0, 0, 1.4], yaw_deg: 90}\n"
                           "    - {t: 3, position: [0, 3, 1.4], yaw_deg: 90}\n"
                           "    - {t: 9, position: [0, 8, 4.4], yaw_deg: 90, pitch_deg: 30, hold: 1}\n"
                           "    - {t: 11, position: [0, 8, 4.4], yaw_deg: 270}\n"
                           "    - {t: 17, position: [0, 3, 1.4], yaw_deg: 270}\n"
                           "    - {t: 20, position: [0, 0, 1.4], yaw_deg: 450, hold: 2}\n";
  const SceneSetup setup = parseSceneYaml(yaml, "s.yaml");
  ASSERT_EQ(setup.walk.route.size(), 6u);
  EXPECT_EQ(setup.walk.route[2].hold, 1.0);
  EXPECT_EQ(setup.walk.route[2].pitchDeg, 30.0);
  const RouteTrajectory stair(setup.walk.route);
  EXPECT_EQ(stair.period(), 22);
  EXPECT_NEAR(stair.at(9.5).T_S_I.translation().z(), 4.4, 0.03);  // standing at the top: the hand only
  EXPECT_NEAR(stair.at(3).T_S_I.translation().z(), 1.4, 0.03);
  EXPECT_NEAR(stair.at(9.5).velocity.norm(), 0, 0.03);
  EXPECT_NEAR(elevationDeg(stair.at(9.5)), 30, 3);
  // The turn in place at the top: 180 deg in 1 s, peak 1.875 * 180 = 337 deg/s plus the hand.
  EXPECT_NEAR(std::abs(yawRateDeg(stair.at(10.5))), 337.5, 15);
  const Mismatch m = derivativeMismatch(stair, 0, 22, 0.0093);
  EXPECT_LT(m.velocity, 1e-6);
  EXPECT_LT(m.acceleration, 2e-5);
  EXPECT_LT(m.omega, 1e-6);
  // The loop's whole turn: a lap later the yaw is the same pose.
  EXPECT_LT(rotationAngle(stair.at(1).T_S_I.linear(), stair.at(23).T_S_I.linear()), 1e-9);
}

TEST(SimMotion, BadRoutesNameTheField) {
  const std::string head = std::string(kSceneHead) + "walk:\n  route:\n";
  const std::string a = "    - {t: 0, position: [0, 0, 1.4]}\n", b = "    - {t: 5, position: [5, 0, 1.4]}\n";
  struct Case {
    std::string route, message;
  };
  for (const Case& c : std::vector<Case>{
           {a + b, "s.yaml: walk.route: a route needs at least 3 waypoints (a loop back to the first), got 2"},
           {a + b + "    - {t: 9, position: [0, 1, 1.4]}\n",
            "s.yaml: walk.route[2].position: a route is a loop: the last waypoint must return to the first's position"},
           {a + b + "    - {t: 9, position: [0, 0, 1.4], yaw_deg: 90}\n",
            "s.yaml: walk.route[2].yaw_deg: a route is a loop: the last waypoint's yaw must be the first's up to whole turns"},
           {a + b + "    - {t: 4, position: [0, 0, 1.4]}\n",
            "s.yaml: walk.route[2].t: must be at least 0.05 s after the previous waypoint's t plus its hold"},
           {"    - {t: 1, position: [0, 0, 1.4]}\n" + b + a,
            "s.yaml: walk.route[0].t: the first waypoint must be at t = 0"},
           {a + "    - {t: 5, position: [5, 0, 1.4], hold: -1}\n" + a,
            "s.yaml: walk.route[1].hold: must be 0 or more seconds"},
           {a + "    - {t: 5, position: [5, 0, 1.4], pitch_deg: 95}\n" + a,
            "s.yaml: walk.route[1].pitch_deg: must be in (-90, 90)"},
           {a + "    - {position: [5, 0, 1.4]}\n" + a, "s.yaml: walk.route[1].t: is required"},
           {a + "    - {t: 5}\n" + a, "s.yaml: walk.route[1].position: is required"},
           {a + "    - {t: 5, position: [5, 0, 1.4], roll_deg: 3}\n" + a, "s.yaml: walk.route[1].roll_deg: unknown key"},
           {a + "    - {t: 5, position: [5, 0]}\n" + a, "s.yaml: walk.route[1].position: needs 3 numbers in data"},
       })
    EXPECT_EQ(errorOf(head + c.route), c.message) << c.route;
  EXPECT_EQ(errorOf(std::string(kSceneHead) + "walk: {route: 3}\n"), "s.yaml: walk.route: must be a list");
  // A route built in code is checked the same way.
  EXPECT_THROW(RouteTrajectory({{0, {0, 0, 1}, 0, 0, 0}, {1, {1, 0, 1}, 0, 0, 0}}), InputError);
  try {
    parseMotion("run");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--motion: unknown motion 'run' (expected walk or handheld)");
  }
}
