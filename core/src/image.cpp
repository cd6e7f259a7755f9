#include "core/image.hpp"

#include "core/error.hpp"

namespace thermomap {

std::size_t bytesPerPixel(PixelFormat format) {
  switch (format) {
    case PixelFormat::Gray8: return 1;
    case PixelFormat::Gray16: return 2;
    case PixelFormat::Rgb8: return 3;
    case PixelFormat::Bgr8: return 3;
    case PixelFormat::BayerRggb8: return 1;
    case PixelFormat::Float32: return 4;
  }
  return 0;
}

const char* encodingName(PixelFormat format) {
  switch (format) {
    case PixelFormat::Gray8: return "mono8";
    case PixelFormat::Gray16: return "mono16";
    case PixelFormat::Rgb8: return "rgb8";
    case PixelFormat::Bgr8: return "bgr8";
    case PixelFormat::BayerRggb8: return "bayer_rggb8";
    case PixelFormat::Float32: return "32FC1";
  }
  return "unknown";
}

PixelFormat pixelFormatFromEncoding(const std::string& encoding) {
  for (PixelFormat f : {PixelFormat::Gray8, PixelFormat::Gray16, PixelFormat::Rgb8, PixelFormat::Bgr8,
                        PixelFormat::BayerRggb8, PixelFormat::Float32})
    if (encoding == encodingName(f)) return f;
  throw InputError("unsupported image encoding '" + encoding +
                   "' (supported: mono8, mono16, rgb8, bgr8, bayer_rggb8, 32FC1)");
}

Image::Image(int w, int h, PixelFormat f, Nanoseconds t)
    : width(w), height(h), format(f), stride(static_cast<std::size_t>(w > 0 ? w : 0) * bytesPerPixel(f)), stamp(t) {
  if (w < 0 || h < 0) throw InputError("image size " + std::to_string(w) + "x" + std::to_string(h) + " is negative");
  data.assign(stride * static_cast<std::size_t>(h), 0);
}

}  // namespace thermomap
