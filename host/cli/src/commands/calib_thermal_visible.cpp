// thermomap calibrate thermal-visible: T_thermal_visible from the two LiDAR-camera extrinsics or
// from a stereo calibration on target views, written as YAML and (with --rig) into the rig YAML
// the mapper reads (rgb/thermal T_cam_L replaced, everything else kept).
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "commands/calib_commands.hpp"
#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "drivers/rig_yaml.hpp"
#include "estimator/calib/thermal_visible.hpp"
#include "host/cloud_io.hpp"

namespace thermomap::host {

namespace fs = std::filesystem;

namespace {

struct ThermalVisibleArgs {
  std::string visibleExtrinsic, thermalExtrinsic;                       // from extrinsics
  std::string thermalImages, visibleImages, thermalCamera, visibleCamera;  // stereo
  std::string pattern = "chessboard";
  estimator::IntrinsicsOptions target;
  std::string rig, rigOut, out;
};

std::vector<fs::path> imagesIn(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a folder of images");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff"))
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string transformYaml(const std::string& key, const Eigen::Isometry3d& T) {
  std::ostringstream s;
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = T.matrix();
  s << std::setprecision(12) << key << ":\n  rows: 4\n  cols: 4\n  data: [";
  for (int i = 0; i < 16; ++i) s << (i ? ", " : "") << M.data()[i];
  s << "]\n";
  return s.str();
}

int run(ThermalVisibleArgs& a) {
  const bool fromExtrinsics = !a.visibleExtrinsic.empty() || !a.thermalExtrinsic.empty();
  const bool stereo = !a.thermalImages.empty() || !a.visibleImages.empty();
  if (fromExtrinsics == stereo)
    throw UsageError("give either --visible-extrinsic and --thermal-extrinsic, or --thermal-images and --visible-images");
  std::optional<Rig> rig;
  if (!a.rig.empty()) rig = drivers::readRigYaml(a.rig);
  std::ostringstream yaml;
  Eigen::Isometry3d T_T_C;
  if (fromExtrinsics) {
    if (a.visibleExtrinsic.empty() || a.thermalExtrinsic.empty())
      throw UsageError("--visible-extrinsic and --thermal-extrinsic go together");
    const Eigen::Isometry3d T_C_L = readTransformYaml(a.visibleExtrinsic), T_T_L = readTransformYaml(a.thermalExtrinsic);
    T_T_C = estimator::thermalFromVisible(T_T_L, T_C_L);
    if (rig) {
      rig->rgb.T_cam_L = T_C_L;
      rig->thermal.T_cam_L = T_T_L;
    }
    yaml << "# T_thermal_visible = T_thermal_lidar * T_visible_lidar^-1 (" << a.thermalExtrinsic << ", "
         << a.visibleExtrinsic << ")\n";
  } else {
    if (a.thermalImages.empty() || a.visibleImages.empty() || a.thermalCamera.empty() || a.visibleCamera.empty())
      throw UsageError("stereo needs --thermal-images, --visible-images, --thermal-camera and --visible-camera");
    a.target.pattern = estimator::parseCalibrationPattern(a.pattern);
    const auto r = estimator::calibrateThermalVisibleStereo(imagesIn(a.thermalImages), imagesIn(a.visibleImages),
                                                            readCameraYaml(a.thermalCamera),
                                                            readCameraYaml(a.visibleCamera), a.target);
    for (const auto& f : r.notFound) std::cout << "target not found in both: " << f << "\n";
    std::cout << "stereo RMS " << r.rms << " px over " << r.used.size() << " pairs\n";
    T_T_C = r.T_thermal_visible;
    if (rig) rig->thermal.T_cam_L = T_T_C * rig->rgb.T_cam_L;  // the visible camera's LiDAR extrinsic is kept
    yaml << "# cv::stereoCalibrate, intrinsics fixed, " << r.used.size() << " pairs\nrms_px: " << r.rms << "\n";
  }
  yaml << transformYaml("T_thermal_visible", T_T_C);
  const Eigen::AngleAxisd aa(T_T_C.linear());
  std::cout << std::fixed << std::setprecision(4) << "T_thermal_visible: rotation " << aa.angle() * 180 / M_PI
            << " deg, translation " << T_T_C.translation().transpose() << " m\n";
  writeFileAtomically(a.out, [&](std::ostream& os) { os << yaml.str(); });
  std::cout << "wrote " << a.out << "\n";
  if (rig) {
    const std::string path = a.rigOut.empty() ? a.rig : a.rigOut;
    drivers::writeRigYaml(path, *rig);
    std::cout << "wrote " << path << "\n";
  }
  return 0;
}

}  // namespace

void addThermalVisibleSubcommand(CLI::App& calibrate, std::function<int()>& runFn) {
  auto a = std::make_shared<ThermalVisibleArgs>();
  CLI::App* s = calibrate.add_subcommand("thermal-visible", "Thermal-to-visible extrinsic, optionally into a rig YAML");
  s->add_option("--visible-extrinsic", a->visibleExtrinsic, "T_camera_lidar YAML of the visible camera");
  s->add_option("--thermal-extrinsic", a->thermalExtrinsic, "T_camera_lidar YAML of the thermal camera");
  s->add_option("--thermal-images", a->thermalImages, "Stereo: folder of thermal target views (paired by sorted name)");
  s->add_option("--visible-images", a->visibleImages, "Stereo: folder of visible target views, same count");
  s->add_option("--thermal-camera", a->thermalCamera, "Stereo: thermal camera YAML");
  s->add_option("--visible-camera", a->visibleCamera, "Stereo: visible camera YAML");
  s->add_option("--pattern", a->pattern, "Stereo target: chessboard | circles | acircles")->capture_default_str();
  s->add_option("--cols", a->target.cols, "Inner corners (or circles) per row")->capture_default_str();
  s->add_option("--rows", a->target.rows, "Inner corners (or circles) per column")->capture_default_str();
  s->add_option("--square", a->target.square, "Corner (or circle) spacing, metres")->capture_default_str();
  s->add_option("--rig", a->rig, "Rig YAML to update (rgb/thermal T_cam_L)");
  s->add_option("--rig-out", a->rigOut, "Where to write the updated rig (default: overwrite --rig)");
  s->add_option("--out", a->out, "T_thermal_visible YAML to write")->required();
  runFn = [a] { return run(*a); };
}

}  // namespace thermomap::host
