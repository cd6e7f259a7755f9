#include "recorded_strings.hpp"

#include "core/error.hpp"
#include "ros/messages.hpp"

namespace thermomap::drivers {

void forEachRecordedString(BagReader& bag, const std::string& topic,
                           const std::function<void(const std::string&, Nanoseconds, const std::string&)>& each) {
  bool present = false;
  for (const BagTopic& t : bag.topics()) present = present || t.name == topic;
  if (!present) return;
  bag.playRaw({topic}, [&](const RawBagMessage& m) {
    const std::string where = bag.path() + ": " + topic + " message at " + std::to_string(m.receiveTime) + " ns";
    if (ros::ros1TypeName(m.type) != "std_msgs/String")
      throw InputError(where + ": expected std_msgs/String, got " + m.type);
    std::string text;
    try {
      text = ros::decodeString(m.encoding, m.data, m.size);
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
    each(text, m.receiveTime, where);
    return true;
  });
}

}  // namespace thermomap::drivers
