#pragma once
// The visible frame encodings the GPU decodes (shaders/visible_decode.glsl), by their shader codes,
// and the row padding its frame buffers allow.
#include <cstddef>
#include <cstdint>
#include <optional>

#include "core/image.hpp"

namespace thermomap::gpu {

inline std::optional<std::uint32_t> visibleFormatCode(PixelFormat f) {
  switch (f) {
    case PixelFormat::Gray8: return 0u;
    case PixelFormat::Rgb8: return 1u;
    case PixelFormat::Bgr8: return 2u;
    case PixelFormat::BayerRggb8: return 3u;
    default: return std::nullopt;
  }
}
inline constexpr const char* kVisibleFormats = "mono8, rgb8, bgr8, bayer_rggb8";
// Rows of a visible frame may be padded by up to this many bytes (a ROS image's step).
inline constexpr std::size_t kVisibleRowPadding = 64;
// Bytes that hold any visible frame of width x height.
inline std::size_t visibleFrameBytes(int width, int height) {
  return (std::size_t(width) * 3 + kVisibleRowPadding) * std::size_t(height);
}

}  // namespace thermomap::gpu
