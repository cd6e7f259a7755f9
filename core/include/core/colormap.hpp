#pragma once
// Colour maps for temperature images: 256 packed RGBA8 entries (R in the low byte), the form
// the GPU fusion and renderers take.
#include <array>
#include <cstdint>
#include <string>

namespace thermomap {

enum class Colormap { Ironbow, Inferno, Jet, Grey };

// "ironbow", "inferno", "jet", "grey" (or "gray"); throws UsageError naming the value otherwise.
Colormap parseColormap(const std::string& name);

// Inferno and jet are OpenCV's tables (cv::applyColorMap over 0..255, compared in the tests);
// ironbow is the usual thermography palette (black, indigo, magenta, orange, yellow, white);
// grey is linear.
std::array<std::uint32_t, 256> colormapLut(Colormap map);

}  // namespace thermomap
