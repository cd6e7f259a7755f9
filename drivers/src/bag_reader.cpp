// Compiled as C++17 (rosbag's headers); the decoding itself lives in ros/messages.cpp.
#include "drivers/bag_reader.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <filesystem>
#include <set>

#include "core/error.hpp"
#include "ros/bag_check.hpp"
#include "ros/messages.hpp"

namespace thermomap::drivers {

struct BagReader::Impl {
  std::string path;
  rosbag::Bag bag;
  std::map<std::string, std::uint64_t> skipped, warnings;
  PointCloud2Options options;
};

namespace {

Nanoseconds ns(const ::ros::Time& t) { return static_cast<Nanoseconds>(t.toNSec()); }

// The sink rosbag copies a message's serialized bytes into.
struct ByteSink {
  std::vector<std::uint8_t>* bytes;
  std::uint8_t* advance(std::uint32_t n) {
    bytes->resize(n);
    return bytes->data();
  }
};

}  // namespace

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such bag file");
  ros::checkBagStructure(path);
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw InputError(path + ": cannot open as a ROS1 bag: " + e.what());
  }
}

BagReader::~BagReader() = default;

const std::string& BagReader::path() const { return impl_->path; }

std::vector<BagTopic> BagReader::topics() const {
  std::map<std::string, BagTopic> byName;
  try {
    rosbag::View all(impl_->bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      BagTopic& t = byName[c->topic];
      t.name = c->topic;
      t.type = c->datatype;
    }
    for (auto& [name, t] : byName) {
      rosbag::View v(impl_->bag, rosbag::TopicQuery(name));
      t.count = v.size();
      if (t.count) {
        t.first = ns(v.getBeginTime());
        t.last = ns(v.getEndTime());
      }
    }
  } catch (const std::exception& e) {
    throw InputError(impl_->path + ": corrupt bag index: " + e.what());
  }
  std::vector<BagTopic> out;
  for (auto& [name, t] : byName) out.push_back(t);
  return out;
}

void BagReader::requireTopic(const std::string& topic) const {
  const std::vector<BagTopic> all = topics();
  for (const BagTopic& t : all)
    if (t.name == topic) return;
  std::string list;
  for (const BagTopic& t : all) list += (list.empty() ? "" : ", ") + t.name + " (" + t.type + ")";
  throw InputError(impl_->path + ": no topic " + topic + " in the bag; it has " + (list.empty() ? "no topics" : list));
}

void BagReader::playRaw(const std::vector<std::string>& topics, const std::function<bool(const RawBagMessage&)>& sink) {
  for (const std::string& t : topics) requireTopic(t);
  std::vector<std::uint8_t> bytes;
  std::uint64_t read = 0;
  try {
    std::unique_ptr<rosbag::View> view = topics.empty() ? std::make_unique<rosbag::View>(impl_->bag)
                                                        : std::make_unique<rosbag::View>(impl_->bag, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& m : *view) {
      ByteSink s{&bytes};
      m.write(s);
      ++read;
      const RawBagMessage raw{m.getTopic(), m.getDataType(), ns(m.getTime()), bytes.data(), bytes.size()};
      if (!sink(raw)) return;
    }
  } catch (const rosbag::BagException& e) {
    throw InputError(impl_->path + ": corrupt bag after " + std::to_string(read) + " messages: " + e.what());
  }
}

void BagReader::play(const std::vector<std::string>& topics, const std::function<bool(const SensorMessage&)>& sink) {
  const std::set<std::string> wanted(topics.begin(), topics.end());
  std::map<std::string, Nanoseconds> lastStamp;
  playRaw(topics, [&](const RawBagMessage& raw) {
    const bool known = ros::isSensorType(raw.type);
    if (!known) {
      if (!wanted.empty()) ++impl_->skipped[raw.topic + ": unsupported message type " + raw.type];
      return true;
    }
    ros::DecodeNotes notes;
    SensorMessage message;
    try {
      message = ros::decodeSensorMessage(raw.topic, raw.type, raw.data, raw.size, impl_->options, notes);
    } catch (const InputError& e) {
      ++impl_->skipped[raw.topic + ": " + e.what()];
      return true;
    }
    if (notes.warning) ++impl_->warnings[raw.topic + ": " + *notes.warning];
    const Nanoseconds stamp = stampOf(message);
    auto [it, first] = lastStamp.emplace(raw.topic, stamp);
    if (!first) {
      if (stamp < it->second) {
        ++impl_->skipped[raw.topic + ": stamp going backwards"];
        return true;
      }
      it->second = stamp;
    }
    return sink(message);
  });
}

const std::map<std::string, std::uint64_t>& BagReader::skipped() const { return impl_->skipped; }
const std::map<std::string, std::uint64_t>& BagReader::warnings() const { return impl_->warnings; }
void BagReader::setPointCloud2Options(const PointCloud2Options& options) { impl_->options = options; }

}  // namespace thermomap::drivers
