#pragma once
// The settings of the camera evidence kept for anomaly candidates (host/camera_evidence.hpp;
// pipeline YAML evidence.*).
#include <cstddef>

namespace thermomap::host {

struct EvidenceConfig {
  std::size_t maxCandidates = 32;
  double cellM = 0.5, hotK = 3.0, coldK = 1.0, matchM = 1.0, minDistanceM = 1.0;
  int every = 4;  // thermal frames between looks (1: every frame; 0: no evidence kept)
  int maxThermalPixels = 320 * 256, maxRgbPixels = 480 * 360;
};

}  // namespace thermomap::host
