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

// As renderSnapshot frames a view, but fixed once for all sessions and in perspective, so that
// every cell shows exactly the same frustum whatever the extent of the session's own map.
Camera frame(const std::vector<MapPoint>& points, const std::string& view, double fovDegrees) {
  Eigen::Vector3d lo, hi;
  for (int k = 0; k < 3; ++k) {
    std::vector<float> v;
    v.reserve(points.size());
    for (const auto& p : points) v.push_back(p.position[k]);
    std::sort(v.begin(), v.end());
    lo[k] = v[std::size_t(0.01 * double(v.size() - 1))];
    hi[k] = v[std::size_t(0.99 * double(v.size() - 1))];
  }
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 0.1);
  Eigen::Vector3d dir(1, -1, 0.8), up(0, 0, 1);
  if (view == "front") dir = {0, -1, 0};
  else if (view == "side") dir = {1, 0, 0};
  else if (view == "top") dir = {0, 0, 1}, up = {0, 1, 0};
  else if (view != "iso") throw UsageError("--views: unknown view '" + view + "' (front, top, side, iso)");
  // A wider margin than a single snapshot: room for the label and the colour bar.
  const double distance = radius / std::tan(0.5 * fovDegrees * M_PI / 180.0) * 1.3;
  return {centre + dir.normalized() * distance, centre, up};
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
    const Camera cam = frame(*sessions.front().points, o.views[std::size_t(r)], so.fovDegrees);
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
