#pragma once
// Surface temperature of the map's voxels. The thermal camera reads apparent temperatures (as a
// camera with emissivity 1 would); a voxel's surface temperature follows from its object
// parameters, emissivity and reflected apparent temperature (core/radiometry.hpp): those of the
// first site emissivity zone containing its centroid, else the site's defaults, else the
// pipeline's radiometry.* (docs/configuration.md). Emissivity 1 leaves the reading as it is.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/emissivity_zones.hpp"
#include "host/map_point.hpp"
#include "host/pipeline_config.hpp"

namespace thermomap::host {

struct SurfaceTemperatureReport {
  double emissivity = 1, reflectedC = 0;  // outside the zones, as applied
  bool reflectedEstimated = false;        // reflectedC is the "auto" estimate
  std::size_t zones = 0;
  std::size_t voxelsInZones = 0;          // observed voxels a zone covered
  std::size_t voxelsWithoutSurface = 0;   // observed voxels no surface temperature explains (NaN)
};

// Once per map, on points whose temperatures are still the camera's (compactMap's): keeps the
// mean in apparentTemperature, turns temperature, its min and max into surface temperatures and
// scales the spread by the local slope. A zone covers a voxel whose centroid lies inside its
// shape grown by `margin` (m; the pipeline: 0, the zones' own shapes carry their margin),
// the centroid turned by R_site_points into the zones' frame (the pipeline: its levelling, since
// the zones lie in the exported map frame and the points are levelled after the anomalies).
SurfaceTemperatureReport toSurfaceTemperature(std::vector<MapPoint>& points, const RadiometryConfig& global,
                                              const EmissivityZones* site, double margin,
                                              const Eigen::Matrix3d& R_site_points = Eigen::Matrix3d::Identity());

// summary.json's "radiometry" object; `site` names the zones (their file, or "scene NAME" for a
// simulated scene's own; "" for none).
nlohmann::json surfaceTemperatureJson(const SurfaceTemperatureReport& report, const std::string& site);

}  // namespace thermomap::host
