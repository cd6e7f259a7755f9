#include "sim/thermal_camera_effects.hpp"

#include <algorithm>
#include <cmath>

#include "sim/noise.hpp"

namespace thermomap::drivers::sim {
namespace {

// Random streams of their own (the sensors' noise uses 1..13, 100 + frame and 1000000 + frame).
constexpr std::uint64_t kIntervalStream = 3'000'000, kDriftStream = 3'000'001;

}  // namespace

ThermalEffectsModel::ThermalEffectsModel(const ThermalCameraEffects& settings, const CameraModel& camera,
                                         std::uint64_t seed, const std::vector<double>& frameTimes, bool enabled)
    : shown_(frameTimes.size()) {
  for (std::size_t k = 0; k < shown_.size(); ++k) shown_[k] = static_cast<int>(k);
  if (!enabled) return;
  const double end = frameTimes.empty() ? 0.0 : frameTimes.back();
  // The intervals, each with its drift; the last one runs past the last frame.
  double start = 0;
  for (std::uint64_t i = 0;; ++i) {
    const double span = settings.ffcMaxIntervalS > 0
                            ? settings.ffcMinIntervalS + (settings.ffcMaxIntervalS - settings.ffcMinIntervalS) *
                                                             uniform01(noiseKey(seed, kIntervalStream, i))
                            : end + 1.0;  // no corrections: one interval over the whole sequence
    drifts_.push_back(settings.driftK * (2.0 * uniform01(noiseKey(seed, kDriftStream, i)) - 1.0));
    start += span;
    if (start > end || settings.ffcMaxIntervalS <= 0) {
      lastEnd_ = start;
      break;
    }
    corrections_.push_back(start);
  }
  // Frames in a correction show the last frame before it.
  for (const double c : corrections_) {
    const auto first = std::lower_bound(frameTimes.begin(), frameTimes.end(), c);
    const int before = static_cast<int>(first - frameTimes.begin()) - 1;
    if (before < 0) continue;  // nothing before it to repeat
    for (auto f = first; f != frameTimes.end() && *f < c + settings.ffcDurationS; ++f)
      shown_[static_cast<std::size_t>(f - frameTimes.begin())] = before;
  }
  cx_ = camera.cx;
  cy_ = camera.cy;
  const double rx = std::max(cx_, camera.width - 1 - cx_), ry = std::max(cy_, camera.height - 1 - cy_);
  const double rMax2 = rx * rx + ry * ry;
  vignettingScale_ = rMax2 > 0 ? -settings.vignettingK / rMax2 : 0.0;
}

double ThermalEffectsModel::offsetK(double t) const {
  if (drifts_.empty() || t < 0) return 0.0;
  // The interval holding t: [corrections_[i - 1], corrections_[i]), the first from 0.
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(corrections_.begin(), corrections_.end(), t) - corrections_.begin());
  const double from = i == 0 ? 0.0 : corrections_[i - 1];
  const double to = i < corrections_.size() ? corrections_[i] : lastEnd_;
  return drifts_[i] * std::clamp((t - from) / (to - from), 0.0, 1.0);
}

}  // namespace thermomap::drivers::sim
