#include "host/snapshot.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.hpp"
#include "gpu/renderer.hpp"
#include "host/cli_parse.hpp"
#include "core/colormap.hpp"

namespace thermomap::host {

namespace {

std::uint32_t pack(int r, int g, int b) {
  return std::uint32_t(std::clamp(r, 0, 255)) | (std::uint32_t(std::clamp(g, 0, 255)) << 8) |
         (std::uint32_t(std::clamp(b, 0, 255)) << 16) | 0xff000000u;
}

std::array<int, 3> unpack(std::uint32_t c) { return {int(c & 255u), int((c >> 8) & 255u), int((c >> 16) & 255u)}; }

// The temperature colours: the shared inferno map (host/colormap.hpp).
std::array<int, 3> colourMap(double t) {
  static const std::array<std::uint32_t, 256> lut = colormapLut(Colormap::Inferno);
  return unpack(lut[std::size_t(std::lround(std::clamp(t, 0.0, 1.0) * 255.0))]);
}

// The fusion's blend of one pixel (shaders/fusion.glsl blendPixel): I_thermal is the colour map's
// entry at the round-to-even level of the normalised temperature, the sum in float, rounded to even.
std::uint32_t fusedColour(std::uint32_t visible, const std::array<std::uint32_t, 256>& lut, float normalised, float w) {
  const float level = std::nearbyint(std::clamp(normalised, 0.0f, 1.0f) * 255.0f);
  const std::array<int, 3> t = unpack(lut[std::size_t(level)]), v = unpack(visible);
  const float wv = 1.0f - w;
  const auto mix = [&](std::size_t k) { return int(std::nearbyint(float(t[k]) * w + float(v[k]) * wv)); };
  return pack(mix(0), mix(1), mix(2));
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

// Robust bounds of the points (of the observed ones where asked and at least 100): the 1st..99th
// percentile per axis.
std::pair<Eigen::Vector3d, Eigen::Vector3d> robustBounds(const std::vector<MapPoint>& points, bool frameObserved) {
  Eigen::Vector3d lo, hi;
  std::size_t observed = 0;
  for (const auto& p : points) observed += p.observations > 0;
  const bool onlyObserved = frameObserved && observed >= 100;
  for (int k = 0; k < 3; ++k) {
    std::vector<float> v;
    v.reserve(points.size());
    for (const auto& p : points)
      if (!onlyObserved || p.observations > 0) v.push_back(p.position[k]);
    std::sort(v.begin(), v.end());
    lo[k] = v[std::size_t(0.01 * double(v.size() - 1))];
    hi[k] = v[std::size_t(0.99 * double(v.size() - 1))];
  }
  return {lo, hi};
}

// The camera: the named view onto the points' robust bounds, with the options' overrides.
gpu::RenderView snapshotView(const std::vector<MapPoint>& points, const SnapshotOptions& o, double voxelSize) {
  const auto [lo, hi] = robustBounds(points, o.frameObserved);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 0.1);
  Eigen::Vector3d dir(1, -1, 0.8), up(0, 0, 1);
  bool ortho = false;
  if (o.view == "front") dir = {0, -1, 0}, ortho = true;
  else if (o.view == "side") dir = {1, 0, 0}, ortho = true;
  else if (o.view == "top") dir = {0, 0, 1}, up = {0, 1, 0}, ortho = true;
  else if (o.view != "iso") throw UsageError("--view: unknown view '" + o.view + "' (front, top, side, iso)");
  if (o.orthographic) ortho = *o.orthographic;
  if (o.up) up = *o.up;
  const double distance = radius / std::tan(0.5 * o.fovDegrees * M_PI / 180.0) * 1.05;
  const Eigen::Vector3d target = o.target.value_or(centre);
  const Eigen::Vector3d eye = o.eye.value_or(target + dir.normalized() * (ortho ? distance + 2 * radius : distance));
  gpu::RenderView view = gpu::RenderView::lookAt(eye, target, up, o.width, o.height, o.fovDegrees, ortho, 2.1 * radius);
  view.sections = o.sections;
  view.splatSize = o.splatSize > 0 ? o.splatSize : 1.5 * voxelSize;
  view.edl = o.edl;
  view.maxSplatRadius = 8;
  return view;
}

// The temperature scale into s: the options' range, else the 2nd..98th percentile of the points'.
void setTemperatureRange(const std::vector<MapPoint>& points, const SnapshotOptions& o, Snapshot& s) {
  std::vector<float> t;
  for (const auto& p : points)
    if (std::isfinite(p.temperature)) t.push_back(p.temperature);
  if (o.range) {
    s.rangeLo = o.range->first;
    s.rangeHi = o.range->second;
  } else if (!t.empty()) {
    std::sort(t.begin(), t.end());
    s.rangeLo = t[std::size_t(0.02 * double(t.size() - 1))];
    s.rangeHi = t[std::size_t(0.98 * double(t.size() - 1))];
  }
  if (!(s.rangeHi > s.rangeLo)) s.rangeHi = s.rangeLo + 1.0f;
}

// One point's colour in the mode (its label: semantic[i], else hot or not).
std::uint32_t pointColour(const MapPoint& p, std::size_t i, const SnapshotOptions& o, const Snapshot& s,
                          const std::array<std::uint32_t, 256>& fusedLut) {
  const std::uint32_t visible = p.coloured() ? pack(p.rgb.x, p.rgb.y, p.rgb.z) : kUncolouredGrey;
  const bool hasT = std::isfinite(p.temperature);
  const float normalised = (p.temperature - s.rangeLo) / (s.rangeHi - s.rangeLo);
  std::uint32_t c = visible;
  switch (o.mode) {
    case RenderMode::Rgb:
      break;
    case RenderMode::Temperature:
      if (hasT) {
        const auto tc = colourMap(normalised);
        c = pack(tc[0], tc[1], tc[2]);
      } else {
        c = pack(90, 90, 90);
      }
      break;
    case RenderMode::Fused:
      if (hasT) c = fusedColour(visible, fusedLut, normalised, p.hotProbability >= 0.5f ? o.wHot : o.wBase);
      break;
    case RenderMode::Semantic: {
      const int label = o.semantic.empty() ? (p.hotProbability >= 0.5f ? 1 : 0) : o.semantic[i];
      c = label > 0 ? pack(230, 30, 30) : label < 0 ? pack(40, 90, 235) : pack(160, 160, 160);
      break;
    }
  }
  return c;
}

std::vector<glm::vec4> makeSplats(const std::vector<MapPoint>& points, const SnapshotOptions& o, const Snapshot& s) {
  const std::array<std::uint32_t, 256> fusedLut = colormapLut(o.fusedColormap);
  std::vector<glm::vec4> splats;
  splats.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    splats.push_back({points[i].position, gpu::packColour(pointColour(points[i], i, o, s, fusedLut))});
  return splats;
}

// The colour bar with degree ticks, on the right of the image.
void drawColourBar(Snapshot& s, const SnapshotOptions& o) {
  cv::Mat img(o.height, o.width, CV_8UC4, s.rgba.data());
  const int barW = std::max(12, o.width / 60), barH = o.height * 3 / 5;
  const int x0 = o.width - barW - std::max(70, o.width / 12), y0 = (o.height - barH) / 2;
  for (int y = 0; y < barH; ++y) {
    const auto c = colourMap(1.0 - double(y) / double(barH - 1));
    cv::rectangle(img, {x0, y0 + y}, {x0 + barW - 1, y0 + y}, cv::Scalar(c[0], c[1], c[2], 255), cv::FILLED);
  }
  cv::rectangle(img, {x0 - 1, y0 - 1}, {x0 + barW, y0 + barH}, cv::Scalar(255, 255, 255, 255), 1);
  const double scale = std::max(0.35, o.height / 1800.0);
  for (int k = 0; k <= 4; ++k) {
    const int y = y0 + (barH - 1) * (4 - k) / 4;
    const double t = double(s.rangeLo) + double(s.rangeHi - s.rangeLo) * k / 4.0;
    cv::line(img, {x0 + barW, y}, {x0 + barW + 5, y}, cv::Scalar(255, 255, 255, 255), 1);
    char label[32];
    std::snprintf(label, sizeof label, "%.1f C", t);
    cv::putText(img, label, {x0 + barW + 8, y + int(5 * scale)}, cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(255, 255, 255, 255), 1, cv::LINE_AA);
  }
}

}  // namespace

RenderMode parseRenderMode(const std::string& name) {
  if (name == "rgb") return RenderMode::Rgb;
  if (name == "temperature") return RenderMode::Temperature;
  if (name == "fused") return RenderMode::Fused;
  if (name == "semantic") return RenderMode::Semantic;
  throw UsageError("--mode: unknown mode '" + name + "' (rgb, temperature, fused, semantic)");
}

Eigen::Vector3d parseVector3(const std::string& text, const std::string& option) {
  const auto v = parseNumbers(text, option, 3);
  return {v[0], v[1], v[2]};
}
Eigen::Vector4d parseVector4(const std::string& text, const std::string& option) {
  const auto v = parseNumbers(text, option, 4);
  return {v[0], v[1], v[2], v[3]};
}
std::pair<int, int> parseSize(const std::string& text, const std::string& option) {
  const auto parts = split(text, 'x');
  try {
    if (parts.size() == 2) {
      const int w = std::stoi(parts[0]), h = std::stoi(parts[1]);
      if (w >= 16 && h >= 16 && w <= 16384 && h <= 16384) return {w, h};
    }
  } catch (const std::exception&) {
  }
  throw UsageError(option + ": '" + text + "' is not WIDTHxHEIGHT within 16..16384");
}

Snapshot renderSnapshot(gpu::Context& context, const std::vector<MapPoint>& points, const SnapshotOptions& o,
                        double voxelSize) {
  if (points.empty()) throw InputError("snapshot: the map has no points");
  const gpu::RenderView view = snapshotView(points, o, voxelSize);
  Snapshot s;
  s.width = o.width;
  s.height = o.height;
  if (o.mode == RenderMode::Temperature || o.mode == RenderMode::Fused) setTemperatureRange(points, o, s);
  if (!o.semantic.empty() && o.semantic.size() != points.size())
    throw InputError("snapshot: " + std::to_string(o.semantic.size()) + " semantic labels for " +
                     std::to_string(points.size()) + " points");
  const std::vector<glm::vec4> splats = makeSplats(points, o, s);
  gpu::SplatRenderer renderer(context, o.width, o.height);
  s.rgba = renderer.render(splats, view);
  if (o.mode == RenderMode::Temperature) drawColourBar(s, o);
  return s;
}

void writePng(const std::filesystem::path& path, const Snapshot& s) {
  cv::Mat rgba(s.height, s.width, CV_8UC4, const_cast<std::uint32_t*>(s.rgba.data()));
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) throw InputError("cannot encode PNG for '" + path.string() + "'");
  const auto tmp = path.parent_path() / (path.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError("cannot write '" + path.string() + "'");
    out.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
    if (!out) throw InputError("cannot write '" + path.string() + "': write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError("cannot write '" + path.string() + "': " + ec.message());
  }
}

}  // namespace thermomap::host
