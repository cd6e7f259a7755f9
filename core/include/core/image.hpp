#pragma once
// An image as sensors deliver it: packed rows of one pixel format, with its capture time.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/time.hpp"

namespace thermomap {

enum class PixelFormat {
  Gray8,       // mono8 (also 8-bit thermal display images)
  Gray16,      // mono16 (radiometric thermal counts)
  Rgb8,        // rgb8
  Bgr8,        // bgr8
  BayerRggb8,  // bayer_rggb8
  Float32,     // one float per pixel (temperature in degrees C, depth in metres)
};

std::size_t bytesPerPixel(PixelFormat format);
// ROS sensor_msgs/Image encoding name ("mono16", "bayer_rggb8", "32FC1").
const char* encodingName(PixelFormat format);
// Throws InputError naming the encoding when it is not one of the above.
PixelFormat pixelFormatFromEncoding(const std::string& encoding);

struct Image {
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::Gray8;
  std::size_t stride = 0;  // bytes per row, at least width * bytesPerPixel(format)
  Nanoseconds stamp = 0;
  std::vector<std::uint8_t> data;

  Image() = default;
  Image(int width, int height, PixelFormat format, Nanoseconds stamp = 0);  // zero-filled, packed rows

  bool empty() const { return width <= 0 || height <= 0; }
  template <class T>
  T* row(int y) {
    return reinterpret_cast<T*>(data.data() + static_cast<std::size_t>(y) * stride);
  }
  template <class T>
  const T* row(int y) const {
    return reinterpret_cast<const T*>(data.data() + static_cast<std::size_t>(y) * stride);
  }
};

}  // namespace thermomap
