#pragma once
// The visible frame encodings the GPU decodes (shaders/visible_decode.glsl), by their shader codes.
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

}  // namespace thermomap::gpu
