// thermomap bag-info B: the topics of a ROS1 bag with their types, message counts, rates and
// time span, as a table or as JSON.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "drivers/bag_reader.hpp"
#include "cli/commands.hpp"

namespace thermomap::host {
namespace {

double rateHz(const drivers::BagTopic& t) {
  return t.count > 1 && t.last > t.first ? static_cast<double>(t.count - 1) / toSeconds(t.last - t.first) : 0.0;
}

}  // namespace

Command addBagInfoCommand(CLI::App& app, const GlobalOptions&) {
  struct Options {
    std::string bag;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  Command c;
  c.app = app.add_subcommand("bag-info", "Topics of a ROS1 bag: types, message counts, rates and time span");
  c.app->add_option("bag", o->bag, "ROS1 bag file")->required();
  c.app->add_flag("--json", o->json, "Print JSON instead of a table");
  c.run = [o] {
    const drivers::BagReader bag(o->bag);
    const std::vector<drivers::BagTopic> topics = bag.topics();
    Nanoseconds first = 0, last = 0;
    std::uint64_t total = 0;
    for (const drivers::BagTopic& t : topics) {
      if (t.count == 0) continue;
      if (total == 0 || t.first < first) first = t.first;
      if (total == 0 || t.last > last) last = t.last;
      total += t.count;
    }
    if (o->json) {
      nlohmann::json j;
      j["path"] = o->bag;
      j["messages"] = total;
      j["start_ns"] = first;
      j["end_ns"] = last;
      j["duration_s"] = toSeconds(last - first);
      j["topics"] = nlohmann::json::array();
      for (const drivers::BagTopic& t : topics)
        j["topics"].push_back({{"name", t.name}, {"type", t.type}, {"count", t.count}, {"first_ns", t.first},
                               {"last_ns", t.last}, {"rate_hz", rateHz(t)}});
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::size_t nameWidth = 5, typeWidth = 4;
    for (const drivers::BagTopic& t : topics) {
      nameWidth = std::max(nameWidth, t.name.size());
      typeWidth = std::max(typeWidth, t.type.size());
    }
    std::printf("bag:      %s\nmessages: %llu\nstart:    %.9f s\nend:      %.9f s\nduration: %.3f s\n\n", o->bag.c_str(),
                static_cast<unsigned long long>(total), toSeconds(first), toSeconds(last), toSeconds(last - first));
    std::printf("%-*s  %-*s  %10s  %10s  %18s  %18s\n", static_cast<int>(nameWidth), "topic", static_cast<int>(typeWidth),
                "type", "messages", "rate (Hz)", "first (s)", "last (s)");
    for (const drivers::BagTopic& t : topics)
      std::printf("%-*s  %-*s  %10llu  %10.3f  %18.6f  %18.6f\n", static_cast<int>(nameWidth), t.name.c_str(),
                  static_cast<int>(typeWidth), t.type.c_str(), static_cast<unsigned long long>(t.count), rateHz(t),
                  toSeconds(t.first), toSeconds(t.last));
    return 0;
  };
  return c;
}

}  // namespace thermomap::host
