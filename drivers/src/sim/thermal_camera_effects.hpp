#pragma once
// The simulated thermal camera's imperfections besides its NETD (core/rig.hpp
// ThermalCameraEffects), as functions of the frame, the time and the pixel, so that any frame
// can be rendered alone: which frames a flat-field correction freezes, the offset drift at time
// t, and the vignetting of a pixel. Deterministic per seed.
//
// The camera was corrected just before the sequence starts; each later correction comes a
// uniform draw of [ffc_min_interval_s, ffc_max_interval_s] after the one before, and the frames
// captured in [start, start + ffc_duration_s) repeat the last frame captured before it. The
// offset grows linearly from 0 at a correction to the interval's drift (uniform in
// [-drift_k, drift_k]) at the next. The vignetting is -vignetting_k (r / r_max)^2, r the distance
// from the principal point and r_max that of the farthest image corner.
#include <cstdint>
#include <vector>

#include "core/camera_model.hpp"
#include "core/rig.hpp"

namespace thermomap::drivers::sim {

class ThermalEffectsModel {
 public:
  // `frameTimes`: the thermal frames' capture times (s since the start, ascending, the first 0);
  // the corrections are drawn up to the last. `enabled` false: no corrections, drift or vignetting.
  ThermalEffectsModel(const ThermalCameraEffects& settings, const CameraModel& camera, std::uint64_t seed,
                      const std::vector<double>& frameTimes, bool enabled);

  // The corrections' start times (s), ascending, up to the last frame's time.
  const std::vector<double>& corrections() const { return corrections_; }
  // The frame whose image frame k shows: k, or while a correction freezes the image the last
  // frame before that correction.
  int shownFrame(int k) const { return shown_[static_cast<std::size_t>(k)]; }
  bool frozen(int k) const { return shownFrame(k) != k; }
  // The offset drift at time t (K).
  double offsetK(double t) const;
  // The vignetting at pixel (x, y) (K, at most 0).
  double vignettingK(int x, int y) const {
    const double dx = x - cx_, dy = y - cy_;
    return vignettingScale_ * (dx * dx + dy * dy);
  }

 private:
  std::vector<double> corrections_;
  std::vector<double> drifts_;  // per interval: drifts_[i] is reached at the end of interval i
  double lastEnd_ = 0;          // where the last interval (after the last correction) ends
  std::vector<int> shown_;
  double cx_ = 0, cy_ = 0, vignettingScale_ = 0;
};

}  // namespace thermomap::drivers::sim
