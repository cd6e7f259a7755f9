#include "drivers/thermal_status.hpp"

#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace thermomap::drivers {
namespace {

constexpr const char* kStates = "idle, imminent, in_progress or complete";

}  // namespace

std::string thermalStatusTopic(const std::string& imageTopic) { return imageTopic + "/status"; }

std::string encodeThermalStatus(const ThermalStatus& status) {
  nlohmann::json o;
  o["ffc"] = status.ffcInProgress ? "in_progress" : "idle";
  o["stamp_ns"] = status.stamp;
  return o.dump();
}

ThermalStatus decodeThermalStatus(const std::string& text, Nanoseconds bagTime, const std::string& where) {
  const nlohmann::json o = nlohmann::json::parse(text, nullptr, false);
  if (o.is_discarded() || !o.is_object()) throw InputError(where + ": not a JSON object: '" + text.substr(0, 80) + "'");
  const auto ffc = o.find("ffc");
  if (ffc == o.end()) throw InputError(where + ": ffc: missing (expected " + kStates + ")");
  const std::string state = ffc->is_string() ? ffc->get<std::string>() : "";
  if (state != "idle" && state != "imminent" && state != "in_progress" && state != "complete")
    throw InputError(where + ": ffc: unknown " + (ffc->is_string() ? "'" + state + "'" : ffc->dump()) + " (expected " +
                     kStates + ")");
  ThermalStatus s;
  s.ffcInProgress = state == "in_progress";
  s.stamp = bagTime;
  if (const auto stamp = o.find("stamp_ns"); stamp != o.end()) {
    if (!stamp->is_number_integer()) throw InputError(where + ": stamp_ns: expected an integer (ns), got " + stamp->dump());
    s.stamp = stamp->get<Nanoseconds>();
  }
  return s;
}

}  // namespace thermomap::drivers
