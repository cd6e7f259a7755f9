// libFuzzer target: PointCloud2 decoding from a field table and a data buffer. The input
// encodes the table (field count, then per field a name from the conventions' names, offset,
// datatype, count), the endianness, point_step, row_step, width, height and the header stamp;
// the rest is the data.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/error.hpp"
#include "drivers/pointcloud2.hpp"

using namespace thermomap;
using namespace thermomap::drivers;

namespace {

struct Input {
  const std::uint8_t* p;
  std::size_t n;
  template <class T>
  T take() {
    T v{};
    const std::size_t k = std::min(sizeof(T), n);
    std::memcpy(&v, p, k);
    p += k;
    n -= k;
    return v;
  }
};

const char* kNames[] = {"x", "y", "z", "intensity", "reflectivity", "ring", "line", "t", "time", "timestamp", "other"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in{data, size};
  PointCloud2Layout layout;
  const int fields = in.take<std::uint8_t>() % 12;
  for (int i = 0; i < fields; ++i) {
    PointField f;
    f.name = kNames[in.take<std::uint8_t>() % (sizeof kNames / sizeof *kNames)];
    f.offset = in.take<std::uint8_t>();
    f.datatype = in.take<std::uint8_t>() % 10;
    f.count = in.take<std::uint8_t>() % 3;
    layout.fields.push_back(f);
  }
  const std::uint8_t flags = in.take<std::uint8_t>();
  layout.isBigEndian = flags & 1;
  layout.pointStep = in.take<std::uint8_t>();
  layout.rowStep = in.take<std::uint16_t>();
  layout.width = in.take<std::uint16_t>();
  layout.height = (flags >> 1) % 8;
  if (flags & 0x80) layout.height = in.take<std::uint32_t>();  // huge heights too
  // As ROS time gives it: uint32 seconds and nanoseconds.
  layout.stamp = static_cast<Nanoseconds>(in.take<std::uint32_t>()) * kNanosecondsPerSecond + in.take<std::uint32_t>() % kNanosecondsPerSecond;
  PointCloud2Options options;
  options.azimuthScanPeriod = 0.05 + (flags >> 4) * 0.01;
  try {
    const DecodedCloud d = decodePointCloud2(layout, in.p, in.n, options);
    const PointCloud& c = d.cloud;
    if (c.points.size() != c.intensity.size() || c.points.size() != c.timeOffset.size()) __builtin_trap();
    if (!c.ring.empty() && c.ring.size() != c.points.size()) __builtin_trap();
    if (c.size() + d.droppedPoints != std::uint64_t{layout.width} * layout.height) __builtin_trap();
  } catch (const InputError&) {
  }
  return 0;
}
