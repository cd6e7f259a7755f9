#include "host/surface_temperature.hpp"

#include <algorithm>
#include <cmath>

#include "core/radiometry.hpp"

namespace thermomap::host {
namespace {

// The "auto" reflected temperature: the median apparent temperature of the observed voxels.
double medianApparent(const std::vector<MapPoint>& points) {
  std::vector<float> t;
  t.reserve(points.size());
  for (const MapPoint& p : points)
    if (std::isfinite(p.temperature)) t.push_back(p.temperature);
  if (t.empty()) return 20.0;  // nothing observed: nothing to convert either
  const auto mid = t.begin() + std::ptrdiff_t(t.size() / 2);
  std::nth_element(t.begin(), mid, t.end());
  return double(*mid);
}

void convert(MapPoint& p, const ObjectParameters& o) {
  const double apparent = p.temperature;
  p.apparentTemperature = p.temperature;
  if (o.emissivity == 1.0) return;  // the reading is the surface's own
  const auto surface = [&](float a) { return float(surfaceTemperature(double(a), o.emissivity, o.reflectedC)); };
  p.temperature = surface(p.temperature);
  p.temperatureMin = surface(p.temperatureMin);
  p.temperatureMax = surface(p.temperatureMax);
  p.temperatureStd = float(double(p.temperatureStd) * surfaceSlope(apparent, o.emissivity, o.reflectedC));
}

}  // namespace

SurfaceTemperatureReport toSurfaceTemperature(std::vector<MapPoint>& points, const RadiometryConfig& global,
                                              const EmissivityZones* site, double margin,
                                              const Eigen::Matrix3d& R_site_points) {
  SurfaceTemperatureReport r;
  r.emissivity = site && site->emissivity ? *site->emissivity : global.emissivity;
  const std::optional<double> reflected = site && site->reflectedC ? site->reflectedC : global.reflectedC;
  r.reflectedEstimated = !reflected;
  r.reflectedC = reflected ? *reflected : medianApparent(points);
  r.zones = site ? site->zones.size() : 0;
  const ObjectParameters outside{r.emissivity, r.reflectedC};
  for (MapPoint& p : points) {
    if (!std::isfinite(p.temperature)) {
      p.apparentTemperature = p.temperature;
      continue;
    }
    const EmissivityZone* zone =
        r.zones ? site->find(R_site_points * Eigen::Vector3d(p.position.x, p.position.y, p.position.z), margin) : nullptr;
    r.voxelsInZones += zone != nullptr;
    convert(p, zone ? ObjectParameters{zone->emissivity, zone->reflectedC.value_or(r.reflectedC)} : outside);
    r.voxelsWithoutSurface += !std::isfinite(p.temperature);
  }
  return r;
}

nlohmann::json surfaceTemperatureJson(const SurfaceTemperatureReport& r, const std::string& site) {
  return {{"emissivity", r.emissivity},
          {"reflected_temperature_C", r.reflectedC},
          {"reflected_temperature_estimated", r.reflectedEstimated},
          {"site", site.empty() ? nlohmann::json(nullptr) : nlohmann::json(site)},
          {"zones", r.zones},
          {"voxels_in_zones", r.voxelsInZones},
          {"voxels_without_surface_temperature", r.voxelsWithoutSurface}};
}

}  // namespace thermomap::host
