#include "drivers/recorded_thermal_status.hpp"

#include <algorithm>
#include <iterator>

#include "core/error.hpp"
#include "recorded_strings.hpp"

namespace thermomap::drivers {
namespace {

void sortByStamp(std::vector<ThermalStatus>& states) {
  std::stable_sort(states.begin(), states.end(), [](const ThermalStatus& a, const ThermalStatus& b) { return a.stamp < b.stamp; });
}

}  // namespace

RecordedThermalStatus::RecordedThermalStatus(BagReader& bag, const std::string& imageTopic) {
  const std::string topic = thermalStatusTopic(imageTopic);
  forEachRecordedString(bag, topic, [&](const std::string& text, Nanoseconds time, const std::string& where) {
    states_.push_back(decodeThermalStatus(text, time, where));
  });
  sortByStamp(states_);
}

RecordedThermalStatus::RecordedThermalStatus(std::vector<ThermalStatus> states) : states_(std::move(states)) {
  sortByStamp(states_);
}

bool RecordedThermalStatus::ffcInProgress(Nanoseconds frameStamp) const {
  const auto after = std::upper_bound(states_.begin(), states_.end(), frameStamp,
                                      [](Nanoseconds t, const ThermalStatus& s) { return t < s.stamp; });
  return after != states_.begin() && std::prev(after)->ffcInProgress;
}

std::size_t RecordedThermalStatus::corrections() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < states_.size(); ++i) n += states_[i].ffcInProgress && (i == 0 || !states_[i - 1].ffcInProgress);
  return n;
}

}  // namespace thermomap::drivers
