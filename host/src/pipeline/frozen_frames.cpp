#include "frozen_frames.hpp"

#include <cstdlib>
#include <cstring>

namespace thermomap::host {

FrozenFrameFilter::Verdict FrozenFrameFilter::check(const Image& frame) {
  if (status_.recorded()) return status_.ffcInProgress(frame.stamp + offset_) ? Verdict::Flagged : Verdict::Live;
  const bool repeated = repeatsPrevious(frame);
  previous_ = frame;
  return repeated ? Verdict::Repeated : Verdict::Live;
}

bool FrozenFrameFilter::repeatsPrevious(const Image& frame) const {
  const Image& p = previous_;
  if (p.empty() || p.width != frame.width || p.height != frame.height || p.format != frame.format) return false;
  const std::size_t rowBytes = std::size_t(frame.width) * bytesPerPixel(frame.format);
  if (frame.format != PixelFormat::Gray16) {
    for (int y = 0; y < frame.height; ++y)
      if (std::memcmp(p.row<std::uint8_t>(y), frame.row<std::uint8_t>(y), rowBytes) != 0) return false;
    return true;
  }
  // The summed count differences a repeat may reach; live frames pass it within a few rows.
  const double pixels = double(frame.width) * double(frame.height);
  const auto limit = std::uint64_t(kToleranceK / kPerCount_ * pixels);
  std::uint64_t sum = 0;
  for (int y = 0; y < frame.height; ++y) {
    const std::uint16_t* a = p.row<std::uint16_t>(y);
    const std::uint16_t* b = frame.row<std::uint16_t>(y);
    for (int x = 0; x < frame.width; ++x) sum += std::uint64_t(std::abs(int(a[x]) - int(b[x])));
    if (sum > limit) return false;
  }
  return true;
}

}  // namespace thermomap::host
