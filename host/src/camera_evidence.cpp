#include "host/camera_evidence.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "core/colormap.hpp"

namespace thermomap::host {
namespace {

using Key = std::uint64_t;
Key keyOf(const Eigen::Vector3i& c) {
  return (Key(std::uint32_t(c.x()) & 0x1fffffu) << 42) | (Key(std::uint32_t(c.y()) & 0x1fffffu) << 21) |
         Key(std::uint32_t(c.z()) & 0x1fffffu);
}

// The frame's apparent temperatures; empty for a thermal format without them (mono8 display values).
cv::Mat celsiusOf(const Image& t, const ThermalRadiometry& r) {
  if (t.format == PixelFormat::Float32)
    return cv::Mat(t.height, t.width, CV_32F, const_cast<std::uint8_t*>(t.data.data()), t.stride).clone();
  if (t.format != PixelFormat::Gray16) return {};
  cv::Mat counts(t.height, t.width, CV_16U, const_cast<std::uint8_t*>(t.data.data()), t.stride), c;
  counts.convertTo(c, CV_32F, r.gain, r.offset);
  return c;
}

// A pixel of the camera for a world point, if in front of it and inside its image.
// maxR2: the model's maxNormalizedRadius2 (a search: computed once per camera).
std::optional<Eigen::Vector2d> pixelOf(const CameraModel& m, double maxR2, const Eigen::Isometry3d& T_cam_W,
                                       const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = T_cam_W * p;
  if (q.z() < 0.3) return std::nullopt;
  const Eigen::Vector2d xn(q.x() / q.z(), q.y() / q.z());
  if (xn.squaredNorm() > maxR2) return std::nullopt;
  const Eigen::Vector2d uv = m.project(q);
  if (uv.x() < 0 || uv.y() < 0 || uv.x() > m.width - 1 || uv.y() > m.height - 1) return std::nullopt;
  return uv;
}

std::array<Eigen::Vector3d, 8> cornersOf(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::array<Eigen::Vector3d, 8> c;
  for (int k = 0; k < 8; ++k) c[std::size_t(k)] = {(k & 1 ? hi : lo).x(), (k & 2 ? hi : lo).y(), (k & 4 ? hi : lo).z()};
  return c;
}

// The pixel box of a world box in the camera; none unless every corner is in view.
std::optional<cv::Rect2d> boxInView(const CameraModel& m, double maxR2, const Eigen::Isometry3d& T_W_cam,
                                    const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool clampToImage) {
  const Eigen::Isometry3d T_cam_W = T_W_cam.inverse();
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Eigen::Vector3d& c : cornersOf(lo, hi)) {
    std::optional<Eigen::Vector2d> uv = pixelOf(m, maxR2, T_cam_W, c);
    if (!uv) {
      if (!clampToImage) return std::nullopt;
      const Eigen::Vector3d q = T_cam_W * c;
      if (q.z() < 0.3) continue;
      uv = m.project(q);
    }
    x0 = std::min(x0, uv->x()), y0 = std::min(y0, uv->y()), x1 = std::max(x1, uv->x()), y1 = std::max(y1, uv->y());
  }
  if (x0 > x1) return std::nullopt;
  if (clampToImage) {
    x0 = std::max(0.0, x0), y0 = std::max(0.0, y0), x1 = std::min(double(m.width - 1), x1), y1 = std::min(double(m.height - 1), y1);
    if (x0 >= x1 || y0 >= y1) return std::nullopt;
  }
  return cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
}

// The crop of `frame` inside `rect` (at least 64 pixels a side where the frame allows), downscaled
// to at most maxPixels.
CameraCrop cropOf(const cv::Mat& frame, cv::Rect2d rect, int maxPixels, const Eigen::Isometry3d& T_W_cam,
                  const CameraModel& model, double maxR2, bool evenOrigin) {
  const auto widen = [](double& a, double& size, double least, double limit) {
    if (size < least) a -= 0.5 * (least - size), size = least;
    a = std::clamp(a, 0.0, std::max(0.0, limit - size));
    size = std::min(size, limit);
  };
  widen(rect.x, rect.width, 64, frame.cols);
  widen(rect.y, rect.height, 64, frame.rows);
  cv::Rect r(int(std::floor(rect.x)), int(std::floor(rect.y)), int(std::ceil(rect.width)), int(std::ceil(rect.height)));
  if (evenOrigin) r.x &= ~1, r.y &= ~1, r.width &= ~1, r.height &= ~1;  // a Bayer crop keeps its pattern
  r &= cv::Rect(0, 0, frame.cols, frame.rows);
  CameraCrop c;
  c.origin = {double(r.x), double(r.y)};
  c.T_W_cam = T_W_cam;
  c.model = model;
  c.maxRadius2 = maxR2;
  c.pixels = frame(r).clone();
  const double area = double(r.width) * r.height;
  if (area > maxPixels) {
    c.scale = std::sqrt(maxPixels / area);
    cv::resize(c.pixels, c.pixels, cv::Size(), c.scale, c.scale, cv::INTER_AREA);
  }
  return c;
}

// The visible frame's pixels inside the rect as RGB.
cv::Mat visibleRgb(const Image& rgb, const cv::Rect& r) {
  const auto view = [&](int type) {
    return cv::Mat(rgb.height, rgb.width, type, const_cast<std::uint8_t*>(rgb.data.data()), rgb.stride)(r);
  };
  cv::Mat out;
  switch (rgb.format) {
    case PixelFormat::Rgb8: out = view(CV_8UC3).clone(); break;
    case PixelFormat::Bgr8: cv::cvtColor(view(CV_8UC3), out, cv::COLOR_BGR2RGB); break;
    case PixelFormat::BayerRggb8: cv::cvtColor(view(CV_8UC1), out, cv::COLOR_BayerBG2RGB); break;
    case PixelFormat::Gray8: cv::cvtColor(view(CV_8UC1), out, cv::COLOR_GRAY2RGB); break;
    default: break;
  }
  return out;
}

struct Cell {
  int n = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sumOuter = Eigen::Matrix3d::Zero();
  double sumT = 0;
  // Derived:
  Eigen::Vector3d centre, normal;
  double meanT = 0;
  bool planar = false;
  int flag = 0;  // +1 hot, -1 cold
  double deviationK = 0;  // beyond the surface's quartile
};

double quantile(std::vector<double>& v, double q) {
  const std::size_t k = std::size_t(q * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

}  // namespace

std::size_t KeptView::bytes() const {
  const auto size = [](const cv::Mat& m) { return m.total() * m.elemSize(); };
  return size(thermal.pixels) + (rgb ? size(rgb->pixels) : 0);
}

EvidenceKeeper::EvidenceKeeper(const Rig& rig, EvidenceConfig config)
    : rig_(rig), config_(config), T_I_T_(rig.lidar.T_I_L * rig.thermal.T_cam_L.inverse()),
      T_I_C_(rig.lidar.T_I_L * rig.rgb.T_cam_L.inverse()), thermalMaxR2_(rig.thermal.model.maxNormalizedRadius2()),
      rgbMaxR2_(rig.rgb.model.maxNormalizedRadius2()) {}

std::size_t EvidenceKeeper::bytes() const {
  std::size_t b = 0;
  for (const EvidenceCandidate& c : candidates_) b += c.view ? c.view->bytes() : 0;
  return b;
}

void EvidenceKeeper::observe(Nanoseconds stamp, const Image& thermal, const Image* rgb, const Eigen::Isometry3d& T_W_I,
                             std::span<const glm::vec4> pointsW) {
  if (thermalFrames_++ % std::uint64_t(std::max(1, config_.every)) != 0) return;
  const cv::Mat celsius = celsiusOf(thermal, rig_.radiometry);
  if (celsius.empty() || celsius.cols != rig_.thermal.model.width || celsius.rows != rig_.thermal.model.height) return;
  ++looked_;
  const Eigen::Isometry3d T_W_T = T_W_I * T_I_T_, T_W_C = T_W_I * T_I_C_;
  const Eigen::Isometry3d T_T_W = T_W_T.inverse();
  // The scan's points in the thermal view, by cell.
  std::unordered_map<Key, Cell> cells;
  const double inv = 1.0 / config_.cellM;
  for (const glm::vec4& v : pointsW) {
    const Eigen::Vector3d p(v.x, v.y, v.z);
    const std::optional<Eigen::Vector2d> uv = pixelOf(rig_.thermal.model, thermalMaxR2_, T_T_W, p);
    if (!uv) continue;
    const float t = celsius.at<float>(int(std::lround(uv->y())), int(std::lround(uv->x())));
    if (!std::isfinite(t)) continue;
    Cell& c = cells[keyOf((p * inv).array().floor().cast<int>())];
    ++c.n;
    c.sum += p;
    c.sumOuter += p * p.transpose();
    c.sumT += double(t);
  }
  for (auto& [key, c] : cells) {
    if (c.n < 4) continue;
    c.centre = c.sum / c.n;
    c.meanT = c.sumT / c.n;
    const Eigen::Matrix3d cov = c.sumOuter / c.n - c.centre * c.centre.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Eigen::Vector3d ev = es.eigenvalues();
    c.normal = es.eigenvectors().col(0);
    c.planar = ev.sum() > 0 && ev(0) <= 0.1 * ev.sum();
  }
  // Each planar cell against the rest of its surface within a metre.
  const int reach = std::max(1, int(std::lround(1.0 / config_.cellM)));  // the surface within a metre
  std::vector<double> around;
  const auto sameSurface = [](const Cell& c, const Cell& o) {
    return o.planar && std::abs(o.normal.dot(c.normal)) >= 0.9 && std::abs(c.normal.dot(o.centre - c.centre)) <= 0.15;
  };
  const double screenK = 0.5 * std::min(config_.hotK, config_.coldK);
  for (auto& [key, c] : cells) {
    if (!c.planar) continue;
    const Eigen::Vector3i at = (c.centre * inv).array().floor().cast<int>();
    // A cheap screen first: a cell within screenK of the mean of its face neighbours on its surface
    // stands out of no quartile of them by hotK or coldK (the neighbourhood's own quartiles aside,
    // which a whole hot region shares with its inner cells: those are not candidates either).
    double faceSum = 0;
    int faces = 0;
    for (int axis = 0; axis < 3; ++axis)
      for (int step : {-1, 1}) {
        Eigen::Vector3i n = at;
        n[axis] += step;
        const auto it = cells.find(keyOf(n));
        if (it != cells.end() && sameSurface(c, it->second)) faceSum += it->second.meanT, ++faces;
      }
    if (faces >= 2 && std::abs(c.meanT - faceSum / faces) < screenK) continue;
    around.clear();
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          if (!dx && !dy && !dz) continue;
          const auto it = cells.find(keyOf(at + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells.end() || !it->second.planar) continue;
          if (!sameSurface(c, it->second)) continue;
          around.push_back(it->second.meanT);
        }
    if (around.size() < 4) continue;
    const double above = c.meanT - quantile(around, 0.75), below = quantile(around, 0.25) - c.meanT;
    if (above >= config_.hotK) c.flag = 1, c.deviationK = above;
    else if (below >= config_.coldK) c.flag = -1, c.deviationK = below;
  }
  // Touching flagged cells of a kind: one candidate each.
  std::unordered_map<Key, char> done;
  for (auto& [key, c] : cells) {
    if (!c.flag || done.count(key)) continue;
    EvidenceCandidate seen;
    seen.hot = c.flag > 0;
    seen.lo = Eigen::Vector3d::Constant(1e300);
    seen.hi = -seen.lo;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
    int n = 0;
    std::vector<Key> stack{key};
    done[key] = 1;
    while (!stack.empty()) {
      const Key k = stack.back();
      stack.pop_back();
      const Cell& m = cells.at(k);
      sum += m.sum;
      n += m.n;
      normal += normal.dot(m.normal) < 0 ? -m.normal : m.normal;
      const Eigen::Vector3d cellLo = (m.centre * inv).array().floor() * config_.cellM;
      seen.lo = seen.lo.cwiseMin(cellLo);
      seen.hi = seen.hi.cwiseMax(cellLo + Eigen::Vector3d::Constant(config_.cellM));
      seen.contrastK = std::max(seen.contrastK, m.deviationK);
      const Eigen::Vector3i at = (m.centre * inv).array().floor().cast<int>();
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const Key nk = keyOf(at + Eigen::Vector3i(dx, dy, dz));
            const auto it = cells.find(nk);
            if (it == cells.end() || it->second.flag != c.flag || done.count(nk)) continue;
            done[nk] = 1;
            stack.push_back(nk);
          }
    }
    seen.centre = sum / n;
    seen.normal = normal.normalized();
    if (seen.normal.dot(T_W_T.translation() - seen.centre) < 0) seen.normal = -seen.normal;
    merge(seen);
  }
  for (EvidenceCandidate& c : candidates_) consider(c, stamp, celsius, rgb, T_W_T, T_W_C);
  peakBytes_ = std::max(peakBytes_, bytes());
}

void EvidenceKeeper::merge(const EvidenceCandidate& seen) {
  for (EvidenceCandidate& c : candidates_) {
    if (c.hot != seen.hot) continue;
    const bool overlap = (c.lo.array() <= seen.hi.array()).all() && (seen.lo.array() <= c.hi.array()).all();
    if (!overlap && (c.centre - seen.centre).norm() > config_.matchM) continue;
    c.lo = c.lo.cwiseMin(seen.lo);
    c.hi = c.hi.cwiseMax(seen.hi);
    c.centre = 0.5 * (c.centre + seen.centre);
    c.contrastK = std::max(c.contrastK, seen.contrastK);
    return;
  }
  if (candidates_.size() < config_.maxCandidates) {
    candidates_.push_back(seen);
    return;
  }
  const auto weakest = std::min_element(candidates_.begin(), candidates_.end(), [](const auto& a, const auto& b) {
    return a.contrastK < b.contrastK;
  });
  if (weakest->contrastK < seen.contrastK) *weakest = seen;
}

void EvidenceKeeper::consider(EvidenceCandidate& c, Nanoseconds stamp, const cv::Mat& celsius, const Image* rgb,
                              const Eigen::Isometry3d& T_W_T, const Eigen::Isometry3d& T_W_C) {
  const CameraModel& m = rig_.thermal.model;
  if (!boxInView(m, thermalMaxR2_, T_W_T, c.lo, c.hi, false)) return;
  const Eigen::Vector3d ray = c.centre - T_W_T.translation();
  const double d = ray.norm();
  if (d < config_.minDistanceM) return;
  const std::optional<Eigen::Vector2d> uv = pixelOf(m, thermalMaxR2_, T_W_T.inverse(), c.centre);
  if (!uv) return;
  const double r = std::max(std::abs(uv->x() - m.cx) / (0.5 * m.width), std::abs(uv->y() - m.cy) / (0.5 * m.height));
  const double score = std::abs(c.normal.dot(ray / d)) * (1 - 0.5 * r * r) / std::max(d, 2.0);
  if (c.view && score <= 1.05 * c.view->score) return;
  const Eigen::Vector3d context = Eigen::Vector3d::Constant(1.0);
  KeptView v;
  v.frame = thermalFrames_ - 1;
  v.stamp = stamp;
  v.score = score;
  const std::optional<cv::Rect2d> tr = boxInView(m, thermalMaxR2_, T_W_T, c.lo - context, c.hi + context, true);
  v.thermal = cropOf(celsius, *tr, config_.maxThermalPixels, T_W_T, m, thermalMaxR2_, false);
  if (rgb && rgb->width == rig_.rgb.model.width && rgb->height == rig_.rgb.model.height)
    if (const std::optional<cv::Rect2d> cr = boxInView(rig_.rgb.model, rgbMaxR2_, T_W_C, c.lo - context, c.hi + context, true)) {
      // The crop's place and scale from a header of the frame's size (no pixels), then its pixels as RGB.
      const cv::Mat frameShape(rgb->height, rgb->width, CV_8UC1, const_cast<std::uint8_t*>(rgb->data.data()), rgb->stride);
      CameraCrop crop = cropOf(frameShape, *cr, config_.maxRgbPixels, T_W_C, rig_.rgb.model, rgbMaxR2_,
                               rgb->format == PixelFormat::BayerRggb8);
      const cv::Rect whole(int(crop.origin.x), int(crop.origin.y), int(std::lround(crop.pixels.cols / crop.scale)),
                           int(std::lround(crop.pixels.rows / crop.scale)));
      cv::Mat pixels = visibleRgb(*rgb, whole & cv::Rect(0, 0, rgb->width, rgb->height));
      if (!pixels.empty()) {
        if (crop.scale < 1) cv::resize(pixels, pixels, crop.pixels.size(), 0, 0, cv::INTER_AREA);
        crop.pixels = pixels;
        v.rgb = crop;
      }
    }
  if (c.view) ++replaced_;
  c.view = std::move(v);
}

namespace {

// The anomaly's voxels outlined in a crop: their pixels (a disc of a voxel's size each), the
// outline of that mask drawn, and the mask returned.
cv::Mat outline(cv::Mat& picture, const CameraCrop& crop, const std::vector<Eigen::Vector3d>& voxels, double voxelSize) {
  cv::Mat mask = cv::Mat::zeros(picture.size(), CV_8U);
  const Eigen::Isometry3d T_cam_W = crop.T_W_cam.inverse();
  for (const Eigen::Vector3d& p : voxels) {
    const Eigen::Vector3d q = T_cam_W * p;
    if (q.z() < 0.3) continue;
    const Eigen::Vector2d uv = crop.model.project(q);
    const double px = picture.cols / double(crop.pixels.cols) * crop.scale;  // picture pixels per frame pixel
    const cv::Point at(int(std::lround((uv.x() - crop.origin.x) * px)), int(std::lround((uv.y() - crop.origin.y) * px)));
    const int radius = std::max(1, int(std::lround(0.5 * voxelSize * crop.model.fx / q.z() * px)));
    cv::circle(mask, at, radius, 255, cv::FILLED);
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(picture, contours, -1, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
  cv::drawContours(picture, contours, -1, cv::Scalar(0, 255, 255), 2, cv::LINE_AA);
  return mask;
}

void caption(cv::Mat& picture, const std::string& text) {
  const double scale = std::max(0.45, picture.cols / 1100.0);
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::rectangle(picture, {4, 4}, {12 + size.width, 14 + size.height}, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(picture, text, {8, 9 + size.height}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

// The part of a kept crop around the anomaly's box: the box grown by its own size (at least 48
// crop pixels) each side, within the crop.
CameraCrop framedOn(const CameraCrop& crop, const Anomaly& a) {
  const std::optional<cv::Rect2d> box = boxInView(crop.model, crop.maxRadius2, crop.T_W_cam, a.boxMin, a.boxMax, true);
  if (!box) return crop;
  const double s = crop.scale;
  const double x0 = (box->x - crop.origin.x) * s, y0 = (box->y - crop.origin.y) * s;
  const double w = box->width * s, h = box->height * s, grow = std::max({48.0, w, h});
  cv::Rect r(int(std::floor(x0 - grow)), int(std::floor(y0 - grow)), int(std::ceil(w + 2 * grow)), int(std::ceil(h + 2 * grow)));
  r &= cv::Rect(0, 0, crop.pixels.cols, crop.pixels.rows);
  if (r.width < 8 || r.height < 8) return crop;
  CameraCrop out = crop;
  out.pixels = crop.pixels(r).clone();
  out.origin += cv::Point2d(r.x / s, r.y / s);
  return out;
}

// The thermal crop in ironbow from its 2nd percentile to its hottest pixel, at least 480 pixels wide.
cv::Mat thermalPicture(const cv::Mat& celsius) {
  std::vector<float> t(celsius.begin<float>(), celsius.end<float>());
  t.erase(std::remove_if(t.begin(), t.end(), [](float x) { return !std::isfinite(x); }), t.end());
  std::sort(t.begin(), t.end());
  const float lo = t.empty() ? 0 : t[std::size_t(0.02 * double(t.size() - 1))];
  const float hi = t.empty() ? 1 : std::max(lo + 0.5f, t.back());
  static const std::array<std::uint32_t, 256> lut = colormapLut(Colormap::Ironbow);
  cv::Mat out(celsius.size(), CV_8UC3);
  for (int y = 0; y < celsius.rows; ++y)
    for (int x = 0; x < celsius.cols; ++x) {
      const float v = celsius.at<float>(y, x);
      const std::uint32_t c = lut[std::size_t(std::lround(std::clamp((v - lo) / (hi - lo), 0.0f, 1.0f) * 255.0f))];
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(std::uint8_t(c & 255u), std::uint8_t((c >> 8) & 255u), std::uint8_t((c >> 16) & 255u));
    }
  const double up = std::max(1.0, 480.0 / out.cols);
  if (up > 1) cv::resize(out, out, cv::Size(), up, up, cv::INTER_NEAREST);
  return out;
}

}  // namespace

std::vector<AnomalyEvidence> anomalyEvidence(const EvidenceKeeper& keeper, const std::vector<Anomaly>& anomalies,
                                             const std::vector<MapPoint>& points, const std::vector<int>& anomalyOf) {
  std::vector<AnomalyEvidence> out;
  double voxelSize = 0.05;
  for (const Anomaly& a : anomalies)
    if (a.voxels > 0 && a.areaM2 > 0) voxelSize = std::sqrt(a.areaM2 / a.voxels);
  for (const Anomaly& a : anomalies) {
    // The kept view that sees the anomaly's box best, by the keeper's score for this anomaly.
    const KeptView* best = nullptr;
    double bestScore = 0;
    const Eigen::Vector3d n = a.normal.norm() > 0.5 ? a.normal : Eigen::Vector3d::Zero();
    for (const EvidenceCandidate& c : keeper.candidates()) {
      if (!c.view) continue;
      const CameraCrop& t = c.view->thermal;
      const std::optional<cv::Rect2d> box = boxInView(t.model, t.maxRadius2, t.T_W_cam, a.boxMin, a.boxMax, false);
      if (!box) continue;
      const cv::Rect2d crop(t.origin.x, t.origin.y, t.pixels.cols / t.scale, t.pixels.rows / t.scale);
      if ((*box & crop).area() < 0.9 * box->area()) continue;
      const Eigen::Vector3d ray = a.centroid - t.T_W_cam.translation();
      const double d = ray.norm();
      const double score = (n.norm() > 0 ? std::abs(n.dot(ray / d)) : 0.5) / std::max(d, 2.0);
      if (score > bestScore) best = &*c.view, bestScore = score;
    }
    if (!best) continue;
    std::vector<Eigen::Vector3d> voxels;
    for (std::size_t i = 0; i < points.size() && i < anomalyOf.size(); ++i)
      if (anomalyOf[i] == a.id) voxels.push_back({points[i].position.x, points[i].position.y, points[i].position.z});
    AnomalyEvidence e;
    e.id = a.id;
    e.frame = best->frame;
    e.stamp = best->stamp;
    e.T_W_T = best->thermal.T_W_cam;
    const Eigen::Vector3d ray = a.centroid - e.T_W_T.translation();
    e.distanceM = ray.norm();
    e.incidenceDeg = n.norm() > 0 ? std::acos(std::min(1.0, std::abs(n.dot(ray.normalized())))) * 180 / M_PI : std::nan("");
    const CameraCrop thermal = framedOn(best->thermal, a);
    e.thermalRgb = thermalPicture(thermal.pixels);
    const cv::Mat mask = outline(e.thermalRgb, thermal, voxels, voxelSize);
    cv::Mat spotMask;
    cv::resize(mask, spotMask, thermal.pixels.size(), 0, 0, cv::INTER_NEAREST);
    const bool hot = a.kind == "hot";
    e.spotC = hot ? -1e300 : 1e300;
    for (int y = 0; y < spotMask.rows; ++y)
      for (int x = 0; x < spotMask.cols; ++x)
        if (spotMask.at<std::uint8_t>(y, x)) {
          const double t = thermal.pixels.at<float>(y, x);
          e.spotC = hot ? std::max(e.spotC, t) : std::min(e.spotC, t);
        }
    if (std::abs(e.spotC) > 1e299) e.spotC = std::nan("");
    char text[96];
    std::snprintf(text, sizeof text, "%d: spot %s %.1f C apparent", a.id, hot ? "max" : "min", e.spotC);
    caption(e.thermalRgb, text);
    if (best->rgb) {
      const CameraCrop visible = framedOn(*best->rgb, a);
      e.visibleRgb = visible.pixels.clone();
      const double up = std::max(1.0, 480.0 / e.visibleRgb.cols);
      if (up > 1) cv::resize(e.visibleRgb, e.visibleRgb, cv::Size(), up, up, cv::INTER_LINEAR);
      outline(e.visibleRgb, visible, voxels, voxelSize);
      caption(e.visibleRgb, text);
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace thermomap::host
