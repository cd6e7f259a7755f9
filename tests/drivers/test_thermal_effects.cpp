// The simulated thermal camera's flat-field corrections, offset drift and vignetting: the model
// alone (when, how long, how much, per seed), then in the simulator's images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/simulator.hpp"
#include "sim/thermal_camera_effects.hpp"

namespace thermomap::drivers::sim {
namespace {

std::vector<double> frameTimes(double duration, double rateHz) {
  std::vector<double> t;
  for (int k = 0; k <= int(duration * rateHz); ++k) t.push_back(double(k) / rateHz);
  return t;
}

ThermalEffectsModel model(std::uint64_t seed, double duration = 3600, const ThermalCameraEffects& e = {}) {
  return ThermalEffectsModel(e, defaultRig().thermal.model, seed, frameTimes(duration, 10.0), true);
}

TEST(ThermalEffectsModel, CorrectionsComeEvery30To180SecondsOverTheWholeRange) {
  const ThermalEffectsModel m = model(1);
  const std::vector<double>& c = m.corrections();
  ASSERT_GE(c.size(), 20u);  // an hour at 30-180 s
  EXPECT_LE(c.size(), 120u);
  double shortest = 1e9, longest = 0, previous = 0;  // the camera was corrected just before t = 0
  for (const double t : c) {
    shortest = std::min(shortest, t - previous);
    longest = std::max(longest, t - previous);
    previous = t;
  }
  EXPECT_GE(shortest, 30.0);
  EXPECT_LE(longest, 180.0);
  // Drawn over the range, not near one value.
  EXPECT_LT(shortest, 60.0);
  EXPECT_GT(longest, 150.0);
  EXPECT_LE(c.back(), 3600.0);
}

TEST(ThermalEffectsModel, TheSameSeedGivesTheSameCorrectionsAnotherSeedOthers) {
  EXPECT_EQ(model(7).corrections(), model(7).corrections());
  EXPECT_NE(model(7).corrections(), model(8).corrections());
  EXPECT_NE(model(7).offsetK(20.0), model(8).offsetK(20.0));
}

TEST(ThermalEffectsModel, EachCorrectionFreezesAbout300MsOfFramesOnTheLastFrameBefore) {
  const ThermalEffectsModel m = model(3, 600);
  const std::vector<double> t = frameTimes(600, 10.0);
  ASSERT_FALSE(m.corrections().empty());
  std::size_t frozen = 0;
  for (std::size_t k = 0; k < t.size(); ++k) frozen += m.frozen(int(k));
  EXPECT_EQ(frozen, 3 * m.corrections().size());  // 0.3 s at 10 Hz
  for (const double c : m.corrections()) {
    SCOPED_TRACE(c);
    const int before = int(std::ceil(c * 10.0 - 1e-9)) - 1;  // the last frame captured before c
    ASSERT_GT(before, 0);
    EXPECT_FALSE(m.frozen(before));
    for (int k = before + 1; k <= before + 3; ++k) {
      EXPECT_TRUE(m.frozen(k)) << k;
      EXPECT_EQ(m.shownFrame(k), before);
    }
    EXPECT_FALSE(m.frozen(before + 4));
    EXPECT_EQ(m.shownFrame(before + 4), before + 4);
  }
}

TEST(ThermalEffectsModel, DriftStaysWithinItsBoundAndEachCorrectionResetsIt) {
  ThermalCameraEffects e;
  e.driftK = 0.25;
  const ThermalEffectsModel m = model(5, 1800, e);
  double largest = 0;
  for (double t = 0; t <= 1800; t += 0.05) largest = std::max(largest, std::abs(m.offsetK(t)));
  EXPECT_LE(largest, 0.25);
  EXPECT_GT(largest, 0.15);  // some interval draws a drift near the bound
  EXPECT_EQ(m.offsetK(0.0), 0.0);
  for (const double c : m.corrections()) {
    SCOPED_TRACE(c);
    EXPECT_EQ(m.offsetK(c), 0.0);
    EXPECT_LT(std::abs(m.offsetK(c + 0.1)), 0.25 * 0.1 / 30 + 1e-12);  // slow: at most the bound over 30 s
    EXPECT_GT(std::abs(m.offsetK(c - 1e-6) - m.offsetK(c)), 1e-4);  // a jump back to 0
  }
}

TEST(ThermalEffectsModel, VignettingIsRadialAboutThePrincipalPointAndBounded) {
  ThermalCameraEffects e;
  e.vignettingK = 0.3;
  const ThermalEffectsModel m = model(1, 10, e);
  const CameraModel cam = defaultRig().thermal.model;  // principal point (319.5, 255.5): the image centre
  double lowest = 0;
  for (int y = 0; y < cam.height; y += 7)
    for (int x = 0; x < cam.width; x += 5) {
      const double v = m.vignettingK(x, y);
      lowest = std::min(lowest, v);
      ASSERT_LE(v, 0.0);
      ASSERT_GE(v, -0.3);
      // Mirrored about the principal point, and the same at the same radius.
      ASSERT_DOUBLE_EQ(v, m.vignettingK(cam.width - 1 - x, cam.height - 1 - y));
      ASSERT_DOUBLE_EQ(v, m.vignettingK(cam.width - 1 - x, y));
    }
  EXPECT_DOUBLE_EQ(m.vignettingK(0, 0), -0.3);  // the farthest corner
  EXPECT_GT(m.vignettingK(320, 256), -1e-5);     // next to the centre
  EXPECT_LT(m.vignettingK(0, 256), m.vignettingK(160, 256));  // falls off outwards
  EXPECT_LT(m.vignettingK(160, 256), m.vignettingK(300, 256));
}

TEST(ThermalEffectsModel, DisabledOrZeroedThereAreNone) {
  const std::vector<double> t = frameTimes(400, 10.0);
  const ThermalEffectsModel off(ThermalCameraEffects{}, defaultRig().thermal.model, 1, t, false);
  ThermalCameraEffects zero;
  zero.ffcMaxIntervalS = 0;
  zero.driftK = zero.vignettingK = 0;
  const ThermalEffectsModel zeroed(zero, defaultRig().thermal.model, 1, t, true);
  for (const ThermalEffectsModel* m : {&off, &zeroed}) {
    EXPECT_TRUE(m->corrections().empty());
    for (std::size_t k = 0; k < t.size(); k += 13) EXPECT_FALSE(m->frozen(int(k)));
    EXPECT_EQ(m->offsetK(123.4), 0.0);
    EXPECT_EQ(m->vignettingK(0, 0), 0.0);
  }
}

std::string rigError(const std::string& effects) {
  try {
    parseRigYaml("thermal:\n  effects: " + effects + "\n", "rig.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ThermalEffectsRig, TheSettingsRoundTripAndImpossibleOnesNameTheField) {
  Rig rig = defaultRig();
  rig.thermalEffects = {45.5, 90.25, 0.25, 0.125, 0.375};
  const ThermalCameraEffects back = parseRigYaml(rigToYaml(rig)).thermalEffects;
  EXPECT_EQ(back.ffcMinIntervalS, 45.5);
  EXPECT_EQ(back.ffcMaxIntervalS, 90.25);
  EXPECT_EQ(back.ffcDurationS, 0.25);
  EXPECT_EQ(back.driftK, 0.125);
  EXPECT_EQ(back.vignettingK, 0.375);
  EXPECT_EQ(rigError("{ffc_max_interval_s: 0, drift_k: 0, vignetting_k: 0}"), "");  // all off
  EXPECT_EQ(rigError("{ffc_min_interval_s: 0.2}"),
            "rig.yaml: rig: thermal.effects.ffc_min_interval_s must exceed ffc_duration_s (0.300000), got 0.200000");
  EXPECT_EQ(rigError("{ffc_min_interval_s: 60, ffc_max_interval_s: 40}"),
            "rig.yaml: rig: thermal.effects.ffc_max_interval_s must be 0 (no corrections) or at least ffc_min_interval_s "
            "(60.000000), got 40.000000");
  EXPECT_EQ(rigError("{ffc_duration_s: 0}"), "rig.yaml: rig: thermal.effects.ffc_duration_s must be positive, got 0.000000");
  EXPECT_EQ(rigError("{drift_k: -0.1}"), "rig.yaml: rig: thermal.effects.drift_k must be >= 0, got -0.100000");
  EXPECT_EQ(rigError("{vignetting_k: .nan}"), "rig.yaml: rig: thermal.effects.vignetting_k must be >= 0, got nan");
  EXPECT_NE(rigError("{shutter_s: 1}").find("thermal.effects.shutter_s: unknown key"), std::string::npos)
      << rigError("{shutter_s: 1}");
}

// A rig whose thermal camera corrects every 0.5-0.6 s, so that a short sequence has some.
SimOptions frequentCorrections(double duration) {
  SimOptions o;
  o.duration = duration;
  o.staticStart = 0.2;
  o.rig.thermalEffects.ffcMinIntervalS = 0.5;
  o.rig.thermalEffects.ffcMaxIntervalS = 0.6;
  return o;
}

TEST(SimThermalCamera, FrozenFramesRepeatTheLastFrameBeforeBitForBitWithTheirOwnStamp) {
  const Simulator sim(frequentCorrections(1.0));
  int frozen = 0;
  for (int k = 1; k < sim.frameCount(Sensor::Thermal); ++k) {
    if (!sim.thermalFrozen(k)) continue;
    ++frozen;
    int before = k - 1;
    while (sim.thermalFrozen(before)) --before;
    const Image image = sim.thermalFrame(k), shown = sim.thermalFrame(before);
    EXPECT_EQ(image.data, shown.data) << "frame " << k;
    EXPECT_EQ(image.stamp, sim.recordedStamp(Sensor::Thermal, sim.frameTime(Sensor::Thermal, k)));
  }
  EXPECT_EQ(frozen, 3);  // one correction at 0.5-0.6 s, 0.3 s at 10 Hz; the next one after the end
  // Live frames are not repeats (the NETD alone makes them differ).
  EXPECT_FALSE(sim.thermalFrozen(1));
  EXPECT_NE(sim.thermalFrame(1).data, sim.thermalFrame(0).data);
}

TEST(SimThermalCamera, DriftAndVignettingShiftTheCountsByTheModel) {
  SimOptions o;
  o.duration = 30;  // a frame well into the first interval: its drift is sizeable
  o.rig.thermal.noise = 0;  // the NETD aside, so the difference is the effects alone
  o.rig.thermalEffects.driftK = 0.3;
  o.rig.thermalEffects.vignettingK = 0.3;
  SimOptions plain = o;
  plain.rig.thermalEffects.driftK = plain.rig.thermalEffects.vignettingK = 0;
  const Simulator sim(o), reference(plain);
  const int k = 250;
  const Image a = sim.thermalFrame(k), b = reference.thermalFrame(k);
  const ThermalEffectsModel m(o.rig.thermalEffects, o.rig.thermal.model, o.seed,
                              frameTimes(o.duration, o.rig.thermal.rateHz), true);
  const double drift = m.offsetK(sim.frameTime(Sensor::Thermal, k));
  ASSERT_GT(std::abs(drift), 0.02);
  const double gain = o.rig.radiometry.gain;
  int worst = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const double expected = (drift + m.vignettingK(x, y)) / gain;
      const double got = int(a.row<std::uint16_t>(y)[x]) - int(b.row<std::uint16_t>(y)[x]);
      worst = std::max(worst, int(std::ceil(std::abs(got - expected))));
    }
  EXPECT_LE(worst, 1);  // each image rounds to whole counts
}

TEST(SimThermalCamera, NoiseFreeRunsHaveNoneOfTheEffects) {
  SimOptions o = frequentCorrections(1.3);
  o.noiseFree = true;
  const Simulator sim(o);
  for (int k = 0; k < sim.frameCount(Sensor::Thermal); ++k) EXPECT_FALSE(sim.thermalFrozen(k)) << k;
}

}  // namespace
}  // namespace thermomap::drivers::sim
