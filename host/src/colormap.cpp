#include "host/colormap.hpp"

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace thermomap::host {

namespace {

std::uint32_t pack(int r, int g, int b) {
  return std::uint32_t(r) | (std::uint32_t(g) << 8) | (std::uint32_t(b) << 16) | (255u << 24);
}

std::array<std::uint32_t, 256> fromOpenCv(int code) {
  cv::Mat ramp(256, 1, CV_8U), bgr;
  for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(i) = static_cast<std::uint8_t>(i);
  cv::applyColorMap(ramp, bgr, code);
  std::array<std::uint32_t, 256> lut{};
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = bgr.at<cv::Vec3b>(i);
    lut[std::size_t(i)] = pack(c[2], c[1], c[0]);
  }
  return lut;
}

std::array<std::uint32_t, 256> ironbow() {
  struct Key {
    float at;
    float r, g, b;
  };
  static constexpr Key keys[] = {{0.00f, 0, 0, 0},       {0.15f, 32, 0, 110},   {0.35f, 140, 0, 160},
                                 {0.55f, 220, 50, 80},   {0.75f, 255, 140, 0},  {0.90f, 255, 220, 60},
                                 {1.00f, 255, 255, 255}};
  std::array<std::uint32_t, 256> lut{};
  for (int i = 0; i < 256; ++i) {
    const float t = float(i) / 255.0f;
    std::size_t k = 0;
    while (k + 2 < std::size(keys) && t > keys[k + 1].at) ++k;
    const Key& a = keys[k];
    const Key& b = keys[k + 1];
    const float f = std::clamp((t - a.at) / (b.at - a.at), 0.0f, 1.0f);
    auto mix = [f](float x, float y) { return int(std::lround(x + (y - x) * f)); };
    lut[std::size_t(i)] = pack(mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b));
  }
  return lut;
}

}  // namespace

Colormap parseColormap(const std::string& name) {
  if (name == "ironbow") return Colormap::Ironbow;
  if (name == "inferno") return Colormap::Inferno;
  if (name == "jet") return Colormap::Jet;
  if (name == "grey" || name == "gray") return Colormap::Grey;
  throw UsageError("unknown colour map '" + name + "' (ironbow, inferno, jet, grey)");
}

std::array<std::uint32_t, 256> colormapLut(Colormap map) {
  switch (map) {
    case Colormap::Inferno: return fromOpenCv(cv::COLORMAP_INFERNO);
    case Colormap::Jet: return fromOpenCv(cv::COLORMAP_JET);
    case Colormap::Ironbow: return ironbow();
    case Colormap::Grey: break;
  }
  std::array<std::uint32_t, 256> lut{};
  for (int i = 0; i < 256; ++i) lut[std::size_t(i)] = pack(i, i, i);
  return lut;
}

}  // namespace thermomap::host
