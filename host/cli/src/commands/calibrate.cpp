// thermomap calibrate intrinsics: Zhang's method on a folder of target images, written as
// OpenCV FileStorage YAML (and, with --ros, ROS camera_info YAML). The LiDAR-camera and
// thermal-visible subcommands live in host/src/calib_*.cpp.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <opencv2/core.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "estimator/calib/intrinsics.hpp"
#include "calib_commands.hpp"
#include "cli/commands.hpp"

namespace thermomap::host {

namespace fs = std::filesystem;

namespace {

struct IntrinsicsArgs {
  std::string images, pattern = "chessboard", model = "pinhole", out, ros;
  estimator::IntrinsicsOptions options;
};

cv::Mat cameraMatrix(const CameraModel& c) { return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1); }
cv::Mat distortion(const CameraModel& c) { return (cv::Mat_<double>(1, 5) << c.k1, c.k2, c.p1, c.p2, c.k3); }

std::string openCvYaml(const estimator::IntrinsicsResult& r) {
  cv::FileStorage out(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "image_width" << r.camera.width << "image_height" << r.camera.height;
  out << "camera_matrix" << cameraMatrix(r.camera) << "distortion_coefficients" << distortion(r.camera);
  out << "avg_reprojection_error" << r.rms;
  out << "per_view_reprojection_errors" << cv::Mat(r.perViewError, true);
  out << "views" << "[";
  for (const auto& v : r.used) out << v;
  out << "]";
  out << "views_without_pattern" << "[";
  for (const auto& v : r.notFound) out << v;
  out << "]";
  return out.releaseAndGetString();
}

std::string list(const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(17);
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  return s.str();
}

// camera_calibration_parsers' layout, as ROS drivers read it.
std::string rosYaml(const CameraModel& c, const std::string& name) {
  std::ostringstream s;
  s << "image_width: " << c.width << "\nimage_height: " << c.height << "\ncamera_name: " << name
    << "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << list({c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1})
    << "]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: ["
    << list({c.k1, c.k2, c.p1, c.p2, c.k3}) << "]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: ["
    << list({1, 0, 0, 0, 1, 0, 0, 0, 1}) << "]\nprojection_matrix:\n  rows: 3\n  cols: 4\n  data: ["
    << list({c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0}) << "]\n";
  return s.str();
}

void writeText(const fs::path& path, const std::string& text) {
  writeFileAtomically(path.string(), [&](std::ostream& os) { os << text; });
}

int runIntrinsics(IntrinsicsArgs& a) {
  if (a.model != "pinhole") throw UsageError("--model '" + a.model + "': only pinhole (k1 k2 p1 p2 k3) is supported");
  a.options.pattern = estimator::parseCalibrationPattern(a.pattern);
  if (!fs::is_directory(a.images)) throw InputError(a.images + ": not a folder of images");
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(a.images)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" ||
                                ext == ".bmp" || ext == ".pgm"))
      images.push_back(e.path());
  }
  std::sort(images.begin(), images.end());
  const estimator::IntrinsicsResult r = estimator::calibrateIntrinsics(images, a.options);
  for (const auto& f : r.notFound) std::cout << "pattern not found: " << f << "\n";
  for (std::size_t i = 0; i < r.used.size(); ++i)
    std::cout << "view " << r.used[i] << ": " << r.perViewError[i] << " px\n";
  const CameraModel& c = r.camera;
  std::cout << "RMS reprojection error " << r.rms << " px over " << r.used.size() << " views; fx " << c.fx << " fy "
            << c.fy << " cx " << c.cx << " cy " << c.cy << "; k1 " << c.k1 << " k2 " << c.k2 << " p1 " << c.p1 << " p2 "
            << c.p2 << " k3 " << c.k3 << "\n";
  writeText(a.out, openCvYaml(r));
  std::cout << "wrote " << a.out << "\n";
  if (!a.ros.empty()) {
    writeText(a.ros, rosYaml(c, fs::path(a.out).stem().string()));
    std::cout << "wrote " << a.ros << "\n";
  }
  return 0;
}

}  // namespace

Command addCalibrateCommand(CLI::App& app, const GlobalOptions&) {
  auto args = std::make_shared<IntrinsicsArgs>();
  Command c;
  c.app = app.add_subcommand("calibrate", "Calibrate cameras: intrinsics, LiDAR-camera and thermal-visible extrinsics");
  c.app->require_subcommand(1);
  CLI::App* s = c.app->add_subcommand("intrinsics", "Zhang's method on a folder of target images");
  s->add_option("--images", args->images, "Folder of images of the target")->required();
  s->add_option("--pattern", args->pattern, "chessboard | circles | acircles")->capture_default_str();
  s->add_option("--cols", args->options.cols, "Inner corners (or circles) per row")->required();
  s->add_option("--rows", args->options.rows, "Inner corners (or circles) per column")->required();
  s->add_option("--square", args->options.square, "Corner (or circle) spacing, metres")->required();
  s->add_flag("--fix-aspect", args->options.fixAspect, "Keep fx = fy (CALIB_FIX_ASPECT_RATIO)");
  s->add_option("--model", args->model, "Camera model (pinhole)")->capture_default_str();
  s->add_option("--out", args->out, "OpenCV FileStorage YAML to write")->required();
  s->add_option("--ros", args->ros, "Also write a ROS camera_info YAML to this path");
  auto lidarCamera = std::make_shared<std::function<int()>>();
  auto thermalVisible = std::make_shared<std::function<int()>>();
  addLidarCameraSubcommand(*c.app, *lidarCamera);
  addThermalVisibleSubcommand(*c.app, *thermalVisible);
  c.run = [args, s, app = c.app, lidarCamera, thermalVisible] {
    if (s->parsed()) return runIntrinsics(*args);
    if (app->get_subcommand("lidar-camera")->parsed()) return (*lidarCamera)();
    return (*thermalVisible)();
  };
  return c;
}

}  // namespace thermomap::host
