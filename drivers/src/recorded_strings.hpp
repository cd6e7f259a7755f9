#pragma once
// The std_msgs/String messages recorded on one topic beside a camera (its radiometry, its
// flat-field status), in order; `where` names the bag, topic and time for error messages.
#include <functional>
#include <string>

#include "drivers/bag_reader.hpp"

namespace thermomap::drivers {

// Calls each(text, receiveTime, where) for every message; nothing when the topic is absent.
// A message of another type or one that does not decode is an InputError naming it.
void forEachRecordedString(BagReader& bag, const std::string& topic,
                           const std::function<void(const std::string& text, Nanoseconds receiveTime,
                                                    const std::string& where)>& each);

}  // namespace thermomap::drivers
