// The side-by-side grid of `thermomap compare`.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "host/map_compare.hpp"

namespace thermomap::host {

namespace {

struct Camera {
  Eigen::Vector3d eye, target, up;
};

float percentile(std::vector<float>& v, double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// Framed once, on the first session, and in perspective, so that every cell shows exactly the same
// frustum whatever the extent of the session's own map. The 1st..99th percentile of the points in
// the view's own axes fits the image with a margin for the label and the colour bar.
Camera frame(const std::vector<MapPoint>& points, const std::string& view, double fovDegrees, double aspect) {
  Eigen::Vector3d dir(1, -1, 0.8), up(0, 0, 1);
  if (view == "front") dir = {0, -1, 0};
  else if (view == "side") dir = {1, 0, 0};
  else if (view == "top") dir = {0, 0, 1}, up = {0, 1, 0};
  else if (view != "iso") throw UsageError("--views: unknown view '" + view + "' (front, top, side, iso)");
  dir.normalize();
  const Eigen::Vector3d right = (-dir).cross(up).normalized(), camUp = right.cross(-dir);
  std::vector<float> x, y, z;
  for (const auto& p : points) {
    const Eigen::Vector3d q(p.position.x, p.position.y, p.position.z);
    x.push_back(float(q.dot(right)));
    y.push_back(float(q.dot(camUp)));
    z.push_back(float(q.dot(dir)));
  }
  const double x0 = percentile(x, 0.01), x1 = percentile(x, 0.99), y0 = percentile(y, 0.01),
               y1 = percentile(y, 0.99), z0 = percentile(z, 0.01), z1 = percentile(z, 0.99);
  const Eigen::Vector3d target = right * 0.5 * (x0 + x1) + camUp * 0.5 * (y0 + y1) + dir * 0.5 * (z0 + z1);
  const double tanV = std::tan(0.5 * fovDegrees * M_PI / 180.0), tanH = tanV * aspect;
  const double halfW = std::max(0.5 * (x1 - x0), 0.05), halfH = std::max(0.5 * (y1 - y0), 0.05);
  const double distance = 0.5 * (z1 - z0) + 1.25 * std::max(halfW / tanH, halfH / tanV);
  return {target + dir * distance, target, up};
}

void label(cv::Mat& img, const std::string& text, cv::Point at, double scale) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::rectangle(img, {at.x - 4, at.y - size.height - 4}, {at.x + size.width + 4, at.y + base + 2},
                cv::Scalar(0, 0, 0, 255), cv::FILLED);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

Snapshot renderCompareGrid(gpu::Context& context, const std::vector<GridSession>& sessions, const GridOptions& o) {
  if (sessions.empty() || o.views.empty()) throw UsageError("compare grid: no sessions or no views");
  const int W = o.cellWidth, H = o.cellHeight, cols = int(sessions.size()), rows = int(o.views.size());
  Snapshot grid;
  grid.width = W * cols;
  grid.height = H * rows;
  grid.rgba.assign(std::size_t(grid.width) * std::size_t(grid.height), 0xff000000u);
  grid.rangeLo = o.range.first;
  grid.rangeHi = o.range.second;
  cv::Mat img(grid.height, grid.width, CV_8UC4, grid.rgba.data());
  const double scale = std::max(0.4, H / 900.0);
  for (int r = 0; r < rows; ++r) {
    SnapshotOptions so;
    so.mode = o.mode;
    so.width = W;
    so.height = H;
    so.range = o.range;
    so.orthographic = false;
    const Camera cam = frame(*sessions.front().points, o.views[std::size_t(r)], so.fovDegrees, double(W) / double(H));
    so.eye = cam.eye;
    so.target = cam.target;
    so.up = cam.up;
    for (int c = 0; c < cols; ++c) {
      const GridSession& s = sessions[std::size_t(c)];
      Snapshot cell = renderSnapshot(context, *s.points, so, o.voxelSize);
      cv::Mat tile(H, W, CV_8UC4, cell.rgba.data());
      tile.copyTo(img(cv::Rect(c * W, r * H, W, H)));
      label(img, s.label + " / " + o.views[std::size_t(r)], {c * W + 10, r * H + int(30 * scale)}, scale);
    }
  }
  return grid;
}

}  // namespace thermomap::host
