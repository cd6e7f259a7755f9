#include "host/report_severity.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "core/error.hpp"

namespace thermomap::host {
namespace {

std::vector<SeverityClass> readClasses(const YAML::Node& list, const std::string& where) {
  if (!list.IsSequence() || list.size() == 0) throw InputError(where + ": a list of {from_k, class}");
  std::vector<SeverityClass> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    const YAML::Node n = list[i];
    if (!n.IsMap() || !n["from_k"] || !n["class"]) throw InputError(at + ": needs from_k and class");
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      if (key != "from_k" && key != "class") throw InputError(at + "." + key + ": unknown key (from_k, class)");
    }
    SeverityClass c;
    try {
      c.fromK = n["from_k"].as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(at + ".from_k: not a number");
    }
    c.name = n["class"].as<std::string>();
    if (!std::isfinite(c.fromK) || c.fromK < 0) throw InputError(at + ".from_k: must be a number >= 0");
    if (!out.empty() && c.fromK <= out.back().fromK) throw InputError(at + ".from_k: thresholds must ascend");
    if (c.name.empty()) throw InputError(at + ".class: empty");
    out.push_back(c);
  }
  return out;
}

}  // namespace

SeverityTable defaultSeverityTable() {
  return {{{1, "possible deficiency"}, {4, "probable deficiency"}, {15, "serious"}},
          {{1, "possible deficiency"}, {3, "probable deficiency"}, {6, "serious"}}};
}

SeverityTable readSeverityYaml(const std::filesystem::path& path) {
  const std::string name = path.string();
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(name);
  } catch (const YAML::BadFile&) {
    throw InputError(name + ": cannot open the severity table");
  } catch (const YAML::Exception& e) {
    throw InputError(name + ": not YAML: " + e.what());
  }
  if (!doc.IsMap()) throw InputError(name + ": a map with hot and/or cold");
  SeverityTable t = defaultSeverityTable();
  for (const auto& kv : doc) {
    const std::string key = kv.first.as<std::string>();
    if (key == "hot") t.hot = readClasses(kv.second, name + ": hot");
    else if (key == "cold") t.cold = readClasses(kv.second, name + ": cold");
    else throw InputError(name + ": " + key + ": unknown key (hot, cold)");
  }
  return t;
}

double anomalyDeltaK(const Anomaly& a) {
  if (!std::isfinite(a.surroundingC) || !std::isfinite(a.maxC)) return std::nan("");
  return a.kind == "hot" ? a.maxC - a.surroundingC : a.surroundingC - a.maxC;
}

std::string severityOf(const Anomaly& a, const SeverityTable& table) {
  const double delta = anomalyDeltaK(a);
  if (!std::isfinite(delta)) return "unknown";
  std::string name = "below threshold";
  for (const SeverityClass& c : a.kind == "hot" ? table.hot : table.cold)
    if (delta >= c.fromK) name = c.name;
  return name;
}

}  // namespace thermomap::host
