#include "drivers/pointcloud2.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.hpp"

namespace thermomap::drivers {
namespace {

constexpr double kTwoPi = 6.283185307179586;

std::size_t datatypeSize(std::uint8_t type) {
  switch (type) {
    case 1: case 2: return 1;
    case 3: case 4: return 2;
    case 5: case 6: case 7: return 4;
    case 8: return 8;
    default: return 0;
  }
}

template <class T>
T load(const std::uint8_t* p, bool bigEndian) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (bigEndian) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// One field of the message, resolved and bounds-checked against point_step.
struct Field {
  std::uint32_t offset = 0;
  std::uint8_t type = 0;
  bool present = false;

  double read(const std::uint8_t* point, bool be) const {
    const std::uint8_t* p = point + offset;
    switch (type) {
      case 1: return static_cast<std::int8_t>(*p);
      case 2: return *p;
      case 3: return load<std::int16_t>(p, be);
      case 4: return load<std::uint16_t>(p, be);
      case 5: return load<std::int32_t>(p, be);
      case 6: return load<std::uint32_t>(p, be);
      case 7: return static_cast<double>(load<float>(p, be));
      default: return load<double>(p, be);
    }
  }
};

Field find(const PointCloud2Layout& layout, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (const PointField& f : layout.fields)
      if (f.name == n) {
        const std::size_t size = datatypeSize(f.datatype);
        if (size == 0) throw InputError(std::string("PointCloud2 field ") + n + " has an unknown datatype");
        if (f.count == 0) throw InputError(std::string("PointCloud2 field ") + n + " has count 0");
        if (std::uint64_t{f.offset} + size > layout.pointStep)
          throw InputError(std::string("PointCloud2 field ") + n + " lies outside point_step");
        return {f.offset, f.datatype, true};
      }
  return {};
}

std::uint16_t ringOf(double v) { return v >= 0 && v <= 65535 ? static_cast<std::uint16_t>(v) : 0; }

// The fields the decoder reads, under the names the common drivers give them.
struct CloudFields {
  Field x, y, z, intensity, ring, t, timestamp, time;
};

CloudFields findFields(const PointCloud2Layout& layout) {
  CloudFields f;
  f.x = find(layout, {"x"});
  f.y = find(layout, {"y"});
  f.z = find(layout, {"z"});
  if (!f.x.present) throw InputError("PointCloud2 without x field");
  if (!f.y.present) throw InputError("PointCloud2 without y field");
  if (!f.z.present) throw InputError("PointCloud2 without z field");
  f.intensity = find(layout, {"intensity", "reflectivity", "i"});
  f.ring = find(layout, {"ring", "line"});
  f.t = find(layout, {"t"});
  f.timestamp = find(layout, {"timestamp"});
  f.time = find(layout, {"time"});
  return f;
}

// The rows and columns of points to read, checked against the data size.
struct PointGrid {
  std::uint64_t width = 0, height = 0, rowStep = 0;
};

PointGrid pointGrid(const PointCloud2Layout& layout, std::size_t size) {
  const std::uint64_t width = layout.width;
  std::uint64_t height = layout.height;
  const std::uint64_t count = width * height;
  if (count > 0) {
    if (layout.pointStep == 0) throw InputError("PointCloud2 point_step is 0");
    if (height > 1 && std::uint64_t{layout.rowStep} < width * layout.pointStep)
      throw InputError("PointCloud2 row_step smaller than width * point_step");
    const std::uint64_t rowStep = height > 1 ? layout.rowStep : width * layout.pointStep;
    if ((height - 1) * rowStep + width * layout.pointStep > size)
      throw InputError("PointCloud2 data shorter than height * row_step");
  }
  const std::uint64_t rowStep = height > 1 ? layout.rowStep : width * layout.pointStep;
  // With width 0 a height of billions would run an empty loop for seconds.
  if (count == 0) height = 0;
  return {width, height, rowStep};
}

// The convention the fields imply; `timestamp` in ns until the first point says otherwise.
PointTimeSource timeSourceOf(const CloudFields& f) {
  if (f.t.present) return PointTimeSource::OusterT;
  if (f.timestamp.present) return PointTimeSource::LivoxTimestampNs;  // or s: decided by PointClock
  if (f.time.present) return PointTimeSource::VelodyneTimeS;
  return PointTimeSource::Azimuth;
}

constexpr double kAzimuthSlack = 0.05;  // rad
// Absolute times must be positive; relative ones within ~11 days of the header stamp, so no sum
// or difference below overflows.
constexpr double kAbsoluteLimit = 9.0e18, kRelativeLimit = 1.0e15;

// Each point's time in ns, absolute (LivoxTimestampNs, HesaiTimestampS) or relative to the
// header stamp (the others), read point by point in the cloud's order.
struct PointClock {
  const CloudFields& f;
  PointTimeSource source;
  Nanoseconds headerStamp;
  double azimuthScanPeriod;  // s
  bool unitDecided = false;
  double unitScale = 1.0;  // ns per unit of `timestamp`
  double startYaw = std::numeric_limits<double>::quiet_NaN();

  double ns(const std::uint8_t* p, bool be, double px, double py) {
    switch (source) {
      case PointTimeSource::OusterT: return f.t.read(p, be);
      case PointTimeSource::LivoxTimestampNs:
      case PointTimeSource::HesaiTimestampS: return absoluteNs(f.timestamp.read(p, be));
      case PointTimeSource::VelodyneTimeS: return f.time.read(p, be) * 1e9;
      case PointTimeSource::Azimuth: return azimuthNs(px, py);
    }
    return 0;
  }

  double absoluteNs(double v) {
    if (!unitDecided && std::isfinite(v)) {
      // Livox stamps in ns, Hesai in s: the reading nearer the header stamp is the right one.
      const double header = static_cast<double>(headerStamp);
      unitScale = std::abs(v * 1e9 - header) < std::abs(v - header) ? 1e9 : 1.0;
      source = unitScale == 1.0 ? PointTimeSource::LivoxTimestampNs : PointTimeSource::HesaiTimestampS;
      unitDecided = true;
    }
    return v * unitScale;
  }

  // One start azimuth for the scan (its first point); points a little behind it (other rings of
  // the first firing) get small negative offsets rather than a whole turn.
  double azimuthNs(double px, double py) {
    const double yaw = std::atan2(py, px);
    if (std::isnan(startYaw)) startYaw = yaw;
    double turned = std::fmod(startYaw - yaw, kTwoPi);  // clockwise seen from above
    if (turned < 0) turned += kTwoPi;
    if (turned > kTwoPi - kAzimuthSlack) turned -= kTwoPi;
    return turned / kTwoPi * azimuthScanPeriod * 1e9;
  }
};

bool timeWithinLimits(double ns, bool absolute) {
  return std::isfinite(ns) && (absolute ? (ns >= 0 && ns <= kAbsoluteLimit) : std::abs(ns) <= kRelativeLimit);
}

// The scan stamp and each point's offset from it.
void setScanTimes(PointCloud& c, const std::vector<Nanoseconds>& times, Nanoseconds headerStamp, bool absolute) {
  if (times.empty()) {
    c.stamp = headerStamp;
    return;
  }
  const auto [lo, hi] = std::minmax_element(times.begin(), times.end());
  // Relative conventions keep the header stamp as the scan start unless points precede it.
  c.stamp = absolute ? *lo : std::min(*lo, headerStamp);
  if (*hi - c.stamp > static_cast<Nanoseconds>(std::numeric_limits<std::uint32_t>::max()))
    throw InputError("PointCloud2 point times span more than 4.29 s");
  c.timeOffset.resize(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) c.timeOffset[i] = static_cast<std::uint32_t>(times[i] - c.stamp);
}

}  // namespace

const char* name(PointTimeSource source) {
  switch (source) {
    case PointTimeSource::OusterT: return "t (uint32 ns from scan start)";
    case PointTimeSource::LivoxTimestampNs: return "timestamp (float64 ns absolute)";
    case PointTimeSource::HesaiTimestampS: return "timestamp (float64 s absolute)";
    case PointTimeSource::VelodyneTimeS: return "time (float32 s relative)";
    case PointTimeSource::Azimuth: return "azimuth (no time field)";
  }
  return "unknown";
}

DecodedCloud decodePointCloud2(const PointCloud2Layout& layout, const std::uint8_t* data, std::size_t size,
                               const PointCloud2Options& options) {
  const CloudFields f = findFields(layout);
  const PointGrid grid = pointGrid(layout, size);
  const std::uint64_t count = grid.width * grid.height;
  const bool be = layout.isBigEndian;

  DecodedCloud out;
  PointClock clock{f, timeSourceOf(f), layout.stamp, options.azimuthScanPeriod};
  const bool absolute = clock.source == PointTimeSource::LivoxTimestampNs;
  PointCloud& c = out.cloud;
  c.points.reserve(count);
  c.intensity.reserve(count);
  if (f.ring.present) c.ring.reserve(count);
  std::vector<Nanoseconds> times;
  times.reserve(count);
  for (std::uint64_t row = 0; row < grid.height; ++row)
    for (std::uint64_t col = 0; col < grid.width; ++col) {
      const std::uint8_t* p = data + row * grid.rowStep + col * layout.pointStep;
      const double px = f.x.read(p, be), py = f.y.read(p, be), pz = f.z.read(p, be);
      if (!std::isfinite(px) || !std::isfinite(py) || !std::isfinite(pz) || (px == 0 && py == 0 && pz == 0)) {
        ++out.droppedPoints;
        continue;
      }
      const double ns = clock.ns(p, be, px, py);
      if (!timeWithinLimits(ns, absolute)) {
        ++out.droppedPoints;
        continue;
      }
      times.push_back(absolute ? std::llround(ns) : layout.stamp + std::llround(ns));
      c.points.emplace_back(static_cast<float>(px), static_cast<float>(py), static_cast<float>(pz));
      c.intensity.push_back(f.intensity.present ? static_cast<float>(f.intensity.read(p, be)) : 0.0f);
      if (f.ring.present) c.ring.push_back(ringOf(f.ring.read(p, be)));
    }
  out.timeSource = clock.source;
  setScanTimes(c, times, layout.stamp, absolute);
  return out;
}

}  // namespace thermomap::drivers
