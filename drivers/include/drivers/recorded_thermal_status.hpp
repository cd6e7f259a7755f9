#pragma once
// The flat-field correction states a bag recorded for one thermal image topic
// (thermal_status.hpp), and which frames they flag: the mapper skips a flagged frame, since it
// repeats an image from before the correction.
#include <cstddef>
#include <string>
#include <vector>

#include "drivers/bag_reader.hpp"
#include "drivers/thermal_status.hpp"

namespace thermomap::drivers {

class RecordedThermalStatus {
 public:
  RecordedThermalStatus() = default;  // nothing recorded
  // The std_msgs/String messages of `<imageTopic>/status` (none: !recorded()). Throws InputError
  // naming the bag, the topic and the message's time for a message that cannot be read.
  RecordedThermalStatus(BagReader& bag, const std::string& imageTopic);
  // States as a camera reported them, in any order.
  explicit RecordedThermalStatus(std::vector<ThermalStatus> states);

  bool recorded() const { return !states_.empty(); }
  // Whether the frame stamped `frameStamp` (as recorded) came while a correction was in
  // progress: the state in effect is the last one stamped at or before it (before the first: no).
  bool ffcInProgress(Nanoseconds frameStamp) const;
  // The corrections recorded: in_progress states that follow another state or none.
  std::size_t corrections() const;

 private:
  std::vector<ThermalStatus> states_;  // by stamp
};

}  // namespace thermomap::drivers
