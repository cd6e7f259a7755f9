// thermomap calibrate lidar-camera: targetless extrinsics from cloud/image pairs, written as
// T_camera_lidar YAML (readable by readTransformYaml) with covariance, residual, matches and the
// observability verdict, plus an overlay PNG. A scene that does not constrain every direction is
// an error (exit 1) naming the weak directions: no confident wrong answer.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands/calib_commands.hpp"
#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "estimator/calib/lidar_camera.hpp"
#include "host/cloud_io.hpp"
#include "host/image_io.hpp"

namespace thermomap::host {

namespace fs = std::filesystem;

namespace {

struct LidarCameraArgs {
  std::vector<std::string> clouds, images;
  std::string camera, init, out, overlay;
  bool thermal = false, fixedCanny = false;
  estimator::LidarCameraOptions options;
};

std::string matrixYaml(const double* data, int rows, int cols, const std::string& indent) {
  std::ostringstream s;
  s << std::setprecision(12) << indent << "rows: " << rows << "\n" << indent << "cols: " << cols << "\n" << indent << "data: [";
  for (int i = 0; i < rows * cols; ++i) s << (i ? ", " : "") << data[i];
  s << "]\n";
  return s.str();
}

std::string resultYaml(const estimator::LidarCameraResult& r) {
  std::ostringstream s;
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = r.T_camera_lidar.matrix();
  const Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C = r.covariance;
  s << "# thermomap calibrate lidar-camera: T_camera_lidar maps LiDAR points into the camera frame.\n";
  s << "T_camera_lidar:\n" << matrixYaml(M.data(), 4, 4, "  ");
  s << "# 6x6, order: rotation x y z (rad), translation x y z (m), left perturbation in the camera frame\n";
  s << "covariance:\n" << matrixYaml(C.data(), 6, 6, "  ");
  s << "mean_residual_px: " << r.meanResidualPx << "\nmatches: " << r.matches << "\nlidar_edge_points: "
    << r.lidarEdgePoints << "\nimage_edge_pixels: " << r.imageEdgePixels << "\nobservable: "
    << (r.observable ? "true" : "false") << "\nweak_directions: [";
  for (std::size_t i = 0; i < r.weakDirections.size(); ++i) s << (i ? ", " : "") << '"' << r.weakDirections[i] << '"';
  s << "]\n";
  return s.str();
}

int run(LidarCameraArgs& a) {
  if (a.clouds.size() != a.images.size())
    throw UsageError("--cloud and --image must come in pairs (got " + std::to_string(a.clouds.size()) + " clouds and " +
                     std::to_string(a.images.size()) + " images)");
  const CameraModel camera = readCameraYaml(a.camera);
  camera.validate();
  const Eigen::Isometry3d init = readTransformYaml(a.init);
  a.options.thermal = a.thermal;
  if (a.fixedCanny) a.options.image.autoThresholds = false;
  std::vector<estimator::LidarCameraView> views(a.clouds.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    for (const auto& p : readCloud(a.clouds[i])) {
      views[i].cloud.emplace_back(p.x, p.y, p.z);
      views[i].intensity.push_back(p.w);  // 0 where the file has none: no reflectivity edges
    }
    if (views[i].cloud.empty()) throw InputError(a.clouds[i] + ": the cloud has no points");
    views[i].image = a.thermal ? readThermalImage(a.images[i]) : readVisibleImage(a.images[i]);
    const Image& im = views[i].image;
    if (im.width != camera.width || im.height != camera.height)
      throw InputError(a.images[i] + ": the image is " + std::to_string(im.width) + "x" + std::to_string(im.height) +
                       " but the camera file " + a.camera + " says " + std::to_string(camera.width) + "x" +
                       std::to_string(camera.height));
  }
  const estimator::LidarCameraResult r = estimator::calibrateLidarCamera(views, camera, init, a.options);
  const Eigen::Isometry3d d = r.T_camera_lidar * init.inverse();
  std::cout << std::fixed << std::setprecision(3) << "LiDAR edge points " << r.lidarEdgePoints << ", image edge pixels "
            << r.imageEdgePixels << ", edge matches " << r.matches << ", mean residual " << r.meanResidualPx
            << " px; change from --init " << Eigen::AngleAxisd(d.linear()).angle() * 180 / M_PI << " deg, "
            << d.translation().norm() * 100 << " cm\n";
  if (a.overlay.empty()) a.overlay = (fs::path(a.out).parent_path() / (fs::path(a.out).stem().string() + "_overlay.png")).string();
  writeImage(a.overlay, estimator::renderEdgeOverlay(views.front(), camera, r.T_camera_lidar, a.options));
  std::cout << "wrote " << a.overlay << "\n";
  if (!r.observable) {
    std::string why;
    for (const auto& w : r.weakDirections) why += "\n  " + w;
    throw InputError("lidar-camera calibration: the scene does not constrain the extrinsic (not observable), " +
                     std::to_string(r.matches) + " edge matches; weak directions:" + why);
  }
  writeFileAtomically(a.out, [&](std::ostream& os) { os << resultYaml(r); });
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

void addLidarCameraSubcommand(CLI::App& calibrate, std::function<int()>& runFn) {
  auto a = std::make_shared<LidarCameraArgs>();
  estimator::LidarCameraOptions& o = a->options;
  CLI::App* s = calibrate.add_subcommand("lidar-camera", "Targetless LiDAR-camera extrinsics by edge alignment");
  s->add_option("--cloud", a->clouds, "Point cloud (.pcd .ply .bin) in the LiDAR frame; repeat for several pairs")->required();
  s->add_option("--image", a->images, "Image taken with the cloud; repeat, in the order of --cloud")->required();
  s->add_option("--camera", a->camera, "Camera YAML (OpenCV or ROS camera_info)")->required();
  s->add_option("--init", a->init, "Initial T_camera_lidar YAML")->required();
  s->add_option("--out", a->out, "Result YAML to write")->required();
  s->add_option("--overlay", a->overlay, "Overlay PNG (default <out stem>_overlay.png beside --out)");
  s->add_flag("--thermal", a->thermal, "Thermal camera: temperature edges on the normalised image");
  s->add_flag("--rotation-search,!--no-rotation-search", o.rotationSearch,
              "Also refine from the best of a coarse rotation grid around --init and keep the better (default on)");
  s->add_option("--search-range", o.searchRangeDeg, "Rotation search half range, degrees")->capture_default_str();
  s->add_option("--voxel", o.lidar.voxelSize, "Voxel size for the plane fits, metres")->capture_default_str();
  s->add_flag("--depth-edges,!--no-depth-edges", o.lidar.depthDiscontinuities,
              "Depth-discontinuity edges (object outlines) besides plane intersections (default on)");
  s->add_flag("--ring-edges,!--no-ring-edges", o.lidar.ringEdges,
              "For a single spinning scan (rings detected by elevation): depth edges along each ring, placed "
              "half-way to the background return (default on)");
  s->add_flag("--intensity-edges,!--no-intensity-edges", o.lidar.intensityEdges,
              "Reflectivity edges from the cloud's intensities (default on)");
  s->add_option("--thresholds", o.thresholdsPx, "Coarse-to-fine association radii, pixels (e.g. 10,5,3,2,1.5,1)")
      ->delimiter(',')
      ->capture_default_str();
  s->add_flag("--coarse-search,!--no-coarse-search", o.coarseSearch,
              "Compass search on the edge distance transform before LM (default on)");
  s->add_option("--edge-fraction", o.image.strongFraction,
                "Canny's high threshold passes this fraction of the strongest gradients")
      ->capture_default_str();
  s->add_option("--canny-low", o.image.cannyLow, "Fixed Canny low threshold (with --canny-high: no automatic thresholds)");
  s->add_option("--canny-high", o.image.cannyHigh, "Fixed Canny high threshold");
  s->add_option("--min-contour", o.image.minContourPx, "Shortest image edge kept, pixels")->capture_default_str();
  s->add_option("--blur", o.image.blurSigma, "Gaussian blur before Canny, pixels (visible)")->capture_default_str();
  s->add_option("--thermal-blur", o.image.thermalBlurSigma, "Gaussian blur before Canny, pixels (with --thermal)")
      ->capture_default_str();
  s->add_option("--peak-blur", o.image.peakBlurSigma, "Gaussian blur before the sub-pixel edge peak, pixels (visible)")
      ->capture_default_str();
  s->add_option("--thermal-peak-blur", o.image.thermalPeakBlurSigma,
                "Gaussian blur of the raw temperatures before the sub-pixel edge peak, pixels (with --thermal)")
      ->capture_default_str();
  runFn = [a, s] {
    a->fixedCanny = s->count("--canny-low") + s->count("--canny-high") > 0;
    return run(*a);
  };
}

}  // namespace thermomap::host
