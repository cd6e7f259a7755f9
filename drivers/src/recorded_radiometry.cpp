#include "drivers/recorded_radiometry.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>

#include "core/error.hpp"
#include "recorded_strings.hpp"

namespace thermomap::drivers {
namespace {

std::string radiometryText(const ThermalRadiometry& r) {
  std::ostringstream s;
  s << "degrees C = " << r.gain << " x count " << (r.offset < 0 ? "- " : "+ ") << std::abs(r.offset);
  return s.str();
}

}  // namespace

RecordedRadiometry::RecordedRadiometry(BagReader& bag, const std::string& imageTopic, const ThermalRadiometry& rig)
    : topic_(radiometryTopic(imageTopic)), rig_(rig) {
  forEachRecordedString(bag, topic_, [&](const std::string& text, Nanoseconds time, const std::string& where) {
    scales_.push_back({time, decodeRadiometry(text, where)});
  });
}

RecordedRadiometry::RecordedRadiometry(const std::string& imageTopic, std::vector<RecordedScale> scales,
                                       const ThermalRadiometry& rig)
    : topic_(radiometryTopic(imageTopic)), scales_(std::move(scales)), rig_(rig) {
  std::stable_sort(scales_.begin(), scales_.end(), [](const RecordedScale& a, const RecordedScale& b) { return a.stamp < b.stamp; });
}

ThermalRadiometry RecordedRadiometry::conversion() const {
  return !scales_.empty() && scales_.front().scale.linear() ? scales_.front().scale.radiometry() : rig_;
}

std::string RecordedRadiometry::describe(const std::string& rigSource) const {
  if (scales_.empty()) return radiometryText(rig_) + " (" + rigSource + "; the bag has no " + topic_ + ")";
  const ThermalScale& first = scales_.front().scale;
  const std::string from = first.source.empty() ? "" : ", " + first.source;
  std::string line = first.linear()
                         ? radiometryText(first.radiometry()) + " (" + thermalModeName(first.mode) + from + ", from the bag's " +
                               topic_ + "; " + rigSource + " not used)"
                         : radiometryText(rig_) + " (the bag's " + topic_ + " says raw radiometric counts" + from +
                               ": converted with " + rigSource + ")";
  std::size_t changes = 0;
  for (std::size_t i = 1; i < scales_.size(); ++i) changes += !scales_[i].scale.sameConversion(scales_[i - 1].scale);
  if (changes > 0) line += "; " + std::to_string(changes) + " mode change(s) later in the bag, rescaled into this one";
  return line;
}

void RecordedRadiometry::rescale(Image& image) const {
  if (scales_.size() < 2 || image.format != PixelFormat::Gray16) return;
  const auto after = std::upper_bound(scales_.begin(), scales_.end(), image.stamp,
                                      [](Nanoseconds t, const RecordedScale& s) { return t < s.stamp; });
  if (after == scales_.begin()) return;  // before the first message: taken as recorded under it
  const ThermalScale& in = std::prev(after)->scale;
  const ThermalRadiometry from = in.linear() ? in.radiometry() : rig_, to = conversion();
  if (from.gain == to.gain && from.offset == to.offset) return;
  // count' = (degrees C under `from` - to.offset) / to.gain
  const double a = from.gain / to.gain, b = (from.offset - to.offset) / to.gain;
  for (int y = 0; y < image.height; ++y) {
    std::uint16_t* row = image.row<std::uint16_t>(y);
    for (int x = 0; x < image.width; ++x)
      row[x] = static_cast<std::uint16_t>(std::clamp(std::lround(a * row[x] + b), 0L, 65535L));
  }
}

}  // namespace thermomap::drivers
