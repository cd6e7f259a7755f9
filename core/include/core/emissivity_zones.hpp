#pragma once
// A site's emissivity zones (`thermomap map --site SITE.yaml`, docs/configuration.md "Site
// emissivity zones"): regions of the map frame, boxes or cylinders, each with the emissivity and
// reflected apparent temperature of what is there (bare metal, glass, insulation cladding), and
// the parameters for everything outside them. The first zone containing a point wins.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace thermomap {

// An upright box: [min, max] turned by yawDeg about the vertical axis through its centre,
// counter-clockwise seen from above (x towards y).
struct ZoneBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  double yawDeg = 0;
};

// A cylinder of any axis from a to b (end faces flat, through a and b).
struct ZoneCylinder {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0;
};

struct EmissivityZone {
  std::string name;
  double emissivity = 1;
  std::optional<double> reflectedC;  // degrees C; absent: the site's (or the pipeline's) value
  std::variant<ZoneBox, ZoneCylinder> shape;

  // Whether p lies inside the shape grown by `margin` (m) on every side.
  bool contains(const Eigen::Vector3d& p, double margin = 0) const;
};

struct EmissivityZones {
  // Outside every zone (and a zone's missing reflected temperature); absent: the pipeline's.
  std::optional<double> emissivity, reflectedC;
  std::vector<EmissivityZone> zones;

  // The first zone containing p (grown by margin); nullptr outside all of them.
  const EmissivityZone* find(const Eigen::Vector3d& p, double margin = 0) const;
};

// InputError naming the source and the field on bad input.
EmissivityZones parseEmissivityZones(const std::string& text, const std::string& source);
EmissivityZones readEmissivityZones(const std::filesystem::path& path);
// The YAML readEmissivityZones reads back exactly (numbers with 17 significant digits); the file
// is written atomically.
std::string emissivityZonesYaml(const EmissivityZones& zones);
void writeEmissivityZones(const std::filesystem::path& path, const EmissivityZones& zones);

}  // namespace thermomap
