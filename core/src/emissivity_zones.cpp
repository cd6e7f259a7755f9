#include "core/emissivity_zones.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/yaml_section.hpp"

namespace thermomap {
namespace {

constexpr double kAbsoluteZeroC = -273.15;

void readEmissivity(Section& s, std::optional<double>& emissivity) {
  double e = 0;
  s.read("emissivity", e);
  if (!s.has("emissivity")) return;
  if (!(e > 0 && e <= 1)) s.fail(s.field("emissivity"), "must be in (0, 1], not " + numberText(e));
  emissivity = e;
}

void readReflected(Section& s, std::optional<double>& reflectedC) {
  double t = 0;
  s.read("reflected_temperature", t);
  if (!s.has("reflected_temperature")) return;
  if (!(std::isfinite(t) && t > kAbsoluteZeroC))
    s.fail(s.field("reflected_temperature"), "must be a temperature in degrees C above -273.15, not " + numberText(t));
  reflectedC = t;
}

Eigen::Vector3d needVector3(Section& s, const std::string& key) {
  if (!s.has(key)) s.fail(s.field(key), "missing (a list of three numbers)");
  const Eigen::Vector3d v = s.readVector3(key, Eigen::Vector3d::Zero());
  if (!v.allFinite()) s.fail(s.field(key), "must be finite");
  return v;
}

ZoneBox readBox(Section s) {
  ZoneBox b;
  b.min = needVector3(s, "min");
  b.max = needVector3(s, "max");
  s.read("yaw_deg", b.yawDeg);
  s.finish();
  if (!(b.min.array() < b.max.array()).all()) s.fail(s.field("max"), "must be above min on every axis");
  if (!std::isfinite(b.yawDeg)) s.fail(s.field("yaw_deg"), "must be finite");
  return b;
}

ZoneCylinder readCylinder(Section s) {
  ZoneCylinder c;
  c.a = needVector3(s, "a");
  c.b = needVector3(s, "b");
  if (!s.has("radius")) s.fail(s.field("radius"), "missing");
  s.read("radius", c.radius);
  s.finish();
  if (!(c.radius > 0 && std::isfinite(c.radius))) s.fail(s.field("radius"), "must be positive");
  if (!((c.b - c.a).norm() > 0)) s.fail(s.field("b"), "must differ from a");
  return c;
}

EmissivityZone readZone(Section s) {
  EmissivityZone z;
  s.read("name", z.name);
  std::optional<double> emissivity;
  if (!s.has("emissivity")) s.fail(s.field("emissivity"), "missing");
  readEmissivity(s, emissivity);
  z.emissivity = *emissivity;
  readReflected(s, z.reflectedC);
  const bool box = s.has("box"), cylinder = s.has("cylinder");
  if (box == cylinder)
    s.fail(s.field(box ? "cylinder" : "box"), box ? "a zone has one shape, a box or a cylinder, not both"
                                                  : "missing: a zone needs a box or a cylinder");
  if (box) z.shape = readBox(s.child("box"));
  else z.shape = readCylinder(s.child("cylinder"));
  s.finish();
  return z;
}

bool insideBox(const ZoneBox& b, const Eigen::Vector3d& p, double margin) {
  const Eigen::Vector3d centre = 0.5 * (b.min + b.max), half = 0.5 * (b.max - b.min);
  // Into the box's own frame: turn p back by the yaw about the centre.
  const double yaw = b.yawDeg * M_PI / 180.0, c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d d = p - centre;
  const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  return (local.cwiseAbs() - half).maxCoeff() <= margin;
}

bool insideCylinder(const ZoneCylinder& c, const Eigen::Vector3d& p, double margin) {
  const Eigen::Vector3d axis = c.b - c.a;
  const double length = axis.norm();
  const Eigen::Vector3d u = axis / length;
  const double along = (p - c.a).dot(u);
  if (along < -margin || along > length + margin) return false;
  return (p - c.a - along * u).norm() <= c.radius + margin;
}

void emitVector(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

}  // namespace

bool EmissivityZone::contains(const Eigen::Vector3d& p, double margin) const {
  if (const auto* b = std::get_if<ZoneBox>(&shape)) return insideBox(*b, p, margin);
  return insideCylinder(std::get<ZoneCylinder>(shape), p, margin);
}

const EmissivityZone* EmissivityZones::find(const Eigen::Vector3d& p, double margin) const {
  for (const EmissivityZone& z : zones)
    if (z.contains(p, margin)) return &z;
  return nullptr;
}

EmissivityZones parseEmissivityZones(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": not valid YAML: " + e.what());
  }
  EmissivityZones out;
  if (!root || root.IsNull()) return out;
  Section top(root, "", source);
  readEmissivity(top, out.emissivity);
  readReflected(top, out.reflectedC);
  for (Section& z : top.list("zones")) out.zones.push_back(readZone(std::move(z)));
  top.finish();
  return out;
}

EmissivityZones readEmissivityZones(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open the emissivity zones");
  std::stringstream text;
  text << in.rdbuf();
  return parseEmissivityZones(text.str(), path.string());
}

std::string emissivityZonesYaml(const EmissivityZones& zones) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  if (zones.emissivity) out << YAML::Key << "emissivity" << YAML::Value << *zones.emissivity;
  if (zones.reflectedC) out << YAML::Key << "reflected_temperature" << YAML::Value << *zones.reflectedC;
  out << YAML::Key << "zones" << YAML::Value << YAML::BeginSeq;
  for (const EmissivityZone& z : zones.zones) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << z.name;
    out << YAML::Key << "emissivity" << YAML::Value << z.emissivity;
    if (z.reflectedC) out << YAML::Key << "reflected_temperature" << YAML::Value << *z.reflectedC;
    if (const auto* b = std::get_if<ZoneBox>(&z.shape)) {
      out << YAML::Key << "box" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "min" << YAML::Value;
      emitVector(out, b->min);
      out << YAML::Key << "max" << YAML::Value;
      emitVector(out, b->max);
      out << YAML::Key << "yaw_deg" << YAML::Value << b->yawDeg << YAML::EndMap;
    } else {
      const ZoneCylinder& c = std::get<ZoneCylinder>(z.shape);
      out << YAML::Key << "cylinder" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "a" << YAML::Value;
      emitVector(out, c.a);
      out << YAML::Key << "b" << YAML::Value;
      emitVector(out, c.b);
      out << YAML::Key << "radius" << YAML::Value << c.radius << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void writeEmissivityZones(const std::filesystem::path& path, const EmissivityZones& zones) {
  const std::string text = emissivityZonesYaml(zones);
  writeFileAtomically(path.string(), [&](std::ostream& o) { o << text; });
}

}  // namespace thermomap
