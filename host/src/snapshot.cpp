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
#include <unordered_map>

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

// The 1st..99th percentile per axis of the points flagged (all where `member` is empty).
std::pair<Eigen::Vector3d, Eigen::Vector3d> percentileBox(const std::vector<MapPoint>& points,
                                                          const std::vector<char>& member) {
  Eigen::Vector3d lo, hi;
  for (int k = 0; k < 3; ++k) {
    std::vector<float> v;
    v.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      if (member.empty() || member[i]) v.push_back(points[i].position[k]);
    std::sort(v.begin(), v.end());
    lo[k] = v[std::size_t(0.01 * double(v.size() - 1))];
    hi[k] = v[std::size_t(0.99 * double(v.size() - 1))];
  }
  return {lo, hi};
}

// A world point in the view's pixels (u right, v down) and its depth along the view axis.
Eigen::Vector3d projectToView(const gpu::RenderView& view, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = view.T_V_W * p;
  const double cx = 0.5 * view.width - 0.5, cy = 0.5 * view.height - 0.5;
  if (view.orthographic) return {view.focal * q.x() + cx, view.focal * q.y() + cy, q.z()};
  return {view.focal * q.x() / q.z() + cx, view.focal * q.y() / q.z() + cy, q.z()};
}

std::array<Eigen::Vector3d, 8> corners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::array<Eigen::Vector3d, 8> c;
  for (int k = 0; k < 8; ++k) c[std::size_t(k)] = {(k & 1 ? hi : lo).x(), (k & 2 ? hi : lo).y(), (k & 4 ? hi : lo).z()};
  return c;
}

// The pixel box of the box's corners in the view; empty (x0 > x1) when a corner is behind it.
std::array<double, 4> projectedBox(const gpu::RenderView& view, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::array<double, 4> b{1e300, 1e300, -1e300, -1e300};
  for (const Eigen::Vector3d& c : corners(lo, hi)) {
    const Eigen::Vector3d q = projectToView(view, c);
    if (!view.orthographic && q.z() <= 1e-3) return {1, 1, 0, 0};
    b = {std::min(b[0], q.x()), std::min(b[1], q.y()), std::max(b[2], q.x()), std::max(b[3], q.y())};
  }
  return b;
}

// The pixels on the right that the colour bar and its labels take (drawColourBar).
int colourBarPixels(const SnapshotOptions& o) {
  return o.mode == RenderMode::Temperature ? std::max(12, o.width / 60) + std::max(70, o.width / 12) + 8 : 0;
}

// A view along `dir` (from the eye towards the box) that fits the box into 92 % of the image
// left of the colour bar: the look-at point moved until the box's projection is centred there,
// the distance (perspective) or the scale (orthographic) until it fits.
gpu::RenderView fitView(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& dir,
                        const Eigen::Vector3d& up, bool ortho, const SnapshotOptions& o) {
  const double usable = o.width - colourBarPixels(o);
  const Eigen::Vector3d centre = 0.5 * (lo + hi), d = dir.normalized();
  const double radius = std::max(0.5 * (hi - lo).norm(), 0.1);
  Eigen::Vector3d target = centre;
  double distance = radius / std::tan(0.5 * o.fovDegrees * M_PI / 180.0), orthoHeight = 2 * radius;
  const auto make = [&] {
    const Eigen::Vector3d eye = target - d * (ortho ? distance + 2 * radius : distance);
    return gpu::RenderView::lookAt(eye, target, up, o.width, o.height, o.fovDegrees, ortho, orthoHeight);
  };
  for (int round = 0; round < 3; ++round) {
    // Scale: bisected (geometrically) between 1/20 and 20 times the first guess.
    double a = 0.05, b = 20.0;
    const double base = ortho ? orthoHeight : distance;
    for (int it = 0; it < 30; ++it) {
      const double m = std::sqrt(a * b);
      (ortho ? orthoHeight : distance) = base * m;
      const auto box = projectedBox(make(), lo, hi);
      const bool fits = box[0] <= box[2] && box[0] >= 0.04 * usable && box[2] <= 0.96 * usable &&
                        box[1] >= 0.04 * o.height && box[3] <= 0.96 * o.height;
      (fits ? b : a) = m;
    }
    (ortho ? orthoHeight : distance) = base * b;
    // Centre: move the look-at point by the box's offset from the image centre, in the view plane.
    const gpu::RenderView v = make();
    const auto box = projectedBox(v, lo, hi);
    const double du = 0.5 * (box[0] + box[2]) - 0.5 * usable, dv = 0.5 * (box[1] + box[3]) - 0.5 * o.height;
    const double metresPerPixel = ortho ? 1.0 / v.focal : (v.T_V_W * target).z() / v.focal;
    const Eigen::Matrix3d R_W_V = v.T_V_W.linear().transpose();
    target += R_W_V * Eigen::Vector3d(du, dv, 0) * metresPerPixel;
  }
  return make();
}

// The camera: the named view onto the points' box (the structure's with frameStructure), with the
// options' overrides.
gpu::RenderView snapshotView(const std::vector<MapPoint>& points, const SnapshotOptions& o, double voxelSize,
                             const StructureBox* structure) {
  const auto [lo, hi] = structure ? std::make_pair(structure->lo, structure->hi) : percentileBox(points, {});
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
  gpu::RenderView view;
  if (structure && !o.eye && !o.target) {
    view = fitView(lo, hi, -dir, up, ortho, o);
  } else {
    const double distance = radius / std::tan(0.5 * o.fovDegrees * M_PI / 180.0) * 1.05;
    const Eigen::Vector3d target = o.target.value_or(centre);
    const Eigen::Vector3d eye = o.eye.value_or(target + dir.normalized() * (ortho ? distance + 2 * radius : distance));
    view = gpu::RenderView::lookAt(eye, target, up, o.width, o.height, o.fovDegrees, ortho, 2.1 * radius);
  }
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

// c three quarters of the way to the background: a far return outside the framed structure.
std::uint32_t faded(std::uint32_t c, std::uint32_t background) {
  const std::array<int, 3> a = unpack(c), b = unpack(background);
  return pack((a[0] + 3 * b[0]) / 4, (a[1] + 3 * b[1]) / 4, (a[2] + 3 * b[2]) / 4);
}

std::vector<glm::vec4> makeSplats(const std::vector<MapPoint>& points, const SnapshotOptions& o, const Snapshot& s,
                                  const StructureBox* structure, std::uint32_t background) {
  const std::array<std::uint32_t, 256> fusedLut = colormapLut(o.fusedColormap);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(-1e300), hi = -lo;
  if (structure) {
    const Eigen::Vector3d grow = 0.2 * (structure->hi - structure->lo);
    lo = structure->lo - grow;
    hi = structure->hi + grow;
  }
  std::vector<glm::vec4> splats;
  splats.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint32_t c = pointColour(points[i], i, o, s, fusedLut);
    const Eigen::Vector3d p(points[i].position.x, points[i].position.y, points[i].position.z);
    if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) c = faded(c, background);
    splats.push_back({points[i].position, gpu::packColour(c)});
  }
  return splats;
}

// Each marker: its box's projected outline and its number in a label of its kind's colour.
void drawMarkers(Snapshot& s, const SnapshotOptions& o, const gpu::RenderView& view) {
  cv::Mat img(o.height, o.width, CV_8UC4, s.rgba.data());
  const double scale = std::max(0.55, o.height / 1100.0);
  const int thick = std::max(2, o.height / 400), pad = 3 * thick;
  for (const SnapshotMarker& m : o.markers) {
    const auto b = projectedBox(view, m.boxMin, m.boxMax);
    if (b[0] > b[2]) continue;
    const cv::Point p0(int(std::floor(b[0])) - pad, int(std::floor(b[1])) - pad),
        p1(int(std::ceil(b[2])) + pad, int(std::ceil(b[3])) + pad);
    if (p1.x < 0 || p1.y < 0 || p0.x >= o.width || p0.y >= o.height) continue;
    const cv::Scalar kindColour = m.hot ? cv::Scalar(255, 60, 60, 255) : cv::Scalar(70, 150, 255, 255);
    cv::rectangle(img, p0, p1, cv::Scalar(0, 0, 0, 255), thick + 2, cv::LINE_AA);
    cv::rectangle(img, p0, p1, kindColour, thick, cv::LINE_AA);
    const std::string label = std::to_string(m.id);
    int base = 0;
    const cv::Size size = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, scale, thick, &base);
    const cv::Point l0(std::clamp(p0.x, 0, o.width - size.width - 8), std::clamp(p0.y - size.height - 10, 0, o.height - size.height - 10));
    cv::rectangle(img, l0, {l0.x + size.width + 8, l0.y + size.height + 10}, kindColour, cv::FILLED);
    cv::putText(img, label, {l0.x + 4, l0.y + size.height + 5}, cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(255, 255, 255, 255), thick, cv::LINE_AA);
    s.markers.push_back({m.id, std::max(p0.x, 0), std::max(p0.y, 0), std::min(p1.x, o.width - 1), std::min(p1.y, o.height - 1)});
  }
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

StructureBox structureBox(const std::vector<MapPoint>& points) {
  constexpr double kCell = 0.5;
  StructureBox box;
  if (points.empty()) return box;
  std::size_t observed = 0;
  for (const MapPoint& p : points) observed += p.observations > 0;
  const bool onlyObserved = observed >= 100;
  const auto counted = [&](const MapPoint& p) { return !onlyObserved || p.observations > 0; };
  const auto cellOf = [&](const MapPoint& p) {
    const Eigen::Vector3i c = (Eigen::Vector3d(p.position.x, p.position.y, p.position.z) / kCell).array().floor().cast<int>();
    return (std::uint64_t(std::uint32_t(c.x()) & 0x1fffffu) << 42) | (std::uint64_t(std::uint32_t(c.y()) & 0x1fffffu) << 21) |
           std::uint64_t(std::uint32_t(c.z()) & 0x1fffffu);
  };
  std::unordered_map<std::uint64_t, std::uint32_t> count;
  for (const MapPoint& p : points)
    if (counted(p)) ++count[cellOf(p)];
  // The count-weighted median: half the counted points lie in cells at least this full.
  std::vector<std::uint32_t> full;
  full.reserve(count.size());
  for (const auto& [cell, n] : count) full.push_back(n);
  std::sort(full.begin(), full.end(), std::greater<>());
  std::size_t seen = 0, half = 0;
  for (std::uint32_t n : full) half += n;
  half /= 2;
  std::uint32_t median = 1;
  for (std::uint32_t n : full)
    if ((seen += n) >= half) {
      median = n;
      break;
    }
  const std::uint32_t least = std::max<std::uint32_t>(1, median / 4);
  box.member.assign(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i)
    box.member[i] = counted(points[i]) && count[cellOf(points[i])] >= least;
  std::tie(box.lo, box.hi) = percentileBox(points, box.member);
  return box;
}

double thermalCoverage(const std::vector<MapPoint>& points) {
  const StructureBox s = structureBox(points);
  std::size_t members = 0, seen = 0;
  for (std::size_t i = 0; i < s.member.size(); ++i)
    if (s.member[i]) ++members, seen += std::isfinite(points[i].temperature);
  return members ? double(seen) / double(members) : 0.0;
}

Snapshot renderSnapshot(gpu::Context& context, const std::vector<MapPoint>& points, const SnapshotOptions& o,
                        double voxelSize) {
  if (points.empty()) throw InputError("snapshot: the map has no points");
  std::optional<StructureBox> structure;
  if (o.frameStructure) structure = structureBox(points);
  const gpu::RenderView view = snapshotView(points, o, voxelSize, structure ? &*structure : nullptr);
  Snapshot s;
  s.width = o.width;
  s.height = o.height;
  if (o.mode == RenderMode::Temperature || o.mode == RenderMode::Fused) setTemperatureRange(points, o, s);
  if (!o.semantic.empty() && o.semantic.size() != points.size())
    throw InputError("snapshot: " + std::to_string(o.semantic.size()) + " semantic labels for " +
                     std::to_string(points.size()) + " points");
  const std::vector<glm::vec4> splats = makeSplats(points, o, s, structure ? &*structure : nullptr, view.background);
  gpu::SplatRenderer renderer(context, o.width, o.height);
  s.rgba = renderer.render(splats, view);
  if (o.mode == RenderMode::Temperature) drawColourBar(s, o);
  drawMarkers(s, o, view);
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
