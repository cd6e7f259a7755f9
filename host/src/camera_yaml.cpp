// Camera models and extrinsics from YAML: OpenCV FileStorage or ROS camera_info layouts.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "host/cloud_io.hpp"

namespace thermomap::host {

namespace {

YAML::Node loadYaml(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open '" + path.string() + "'");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  if (text.rfind("%YAML:", 0) == 0) text.erase(0, text.find('\n'));  // OpenCV's non-standard directive
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError("YAML '" + path.string() + "': " + e.what());
  }
}

// A matrix: opencv-matrix / ROS {rows, cols, data}, a flat list, or a list of rows.
std::vector<double> numbers(const YAML::Node& node, const std::string& where, std::size_t expected) {
  std::vector<double> out;
  try {
    if (node.IsMap()) {
      if (!node["data"]) throw InputError(where + ": no 'data'");
      return numbers(node["data"], where, expected);
    }
    if (!node.IsSequence()) throw InputError(where + ": not a matrix");
    for (const auto& item : node) {
      if (item.IsSequence())
        for (const auto& x : item) out.push_back(x.as<double>());
      else
        out.push_back(item.as<double>());
    }
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": " + e.what());
  }
  if (expected && out.size() != expected)
    throw InputError(where + ": " + std::to_string(out.size()) + " numbers, expected " + std::to_string(expected));
  return out;
}

// ROS camera_info's distortion_model (absent in OpenCV FileStorage: plumb_bob).
std::string distortionModel(const YAML::Node& y, const std::string& where) {
  if (!y["distortion_model"]) return "plumb_bob";
  try {
    return y["distortion_model"].as<std::string>();
  } catch (const YAML::Exception& e) {
    throw InputError(where + " field 'distortion_model': " + e.what());
  }
}

// The core camera is a pinhole with radial-tangential distortion (k1 k2 p1 p2 k3) and no skew.
// A model that reduces to it exactly (rational_polynomial with k4 = k5 = k6 = 0) is read; any
// other is an error rather than a silently different lens.
void checkDistortion(const std::string& where, const std::string& model, const std::vector<double>& D) {
  const std::string field = where + " field 'distortion_coefficients'";
  const bool rationalTail = D.size() == 8 && (D[5] != 0 || D[6] != 0 || D[7] != 0);
  if (model == "plumb_bob") {
    if (D.size() != 4 && D.size() != 5 && D.size() != 8 && D.size() != 0)
      throw InputError(field + ": " + std::to_string(D.size()) + " numbers (4, 5 or 8)");
    if (rationalTail) throw InputError(field + ": the rational model (k4..k6) is not supported");
  } else if (model == "rational_polynomial") {
    if (D.size() != 8)
      throw InputError(field + ": " + std::to_string(D.size()) +
                       " numbers for distortion_model 'rational_polynomial' (8: k1 k2 p1 p2 k3 k4 k5 k6)");
    if (rationalTail)
      throw InputError(field + ": distortion_model 'rational_polynomial' has k4 k5 k6 = " + numberText(D[5]) + " " +
                       numberText(D[6]) + " " + numberText(D[7]) +
                       "; the camera model supports only k1 k2 p1 p2 k3 (k4..k6 must be 0)");
  } else if (model == "equidistant" || model == "fisheye") {
    throw InputError(where + " field 'distortion_model': '" + model +
                     "' (fisheye) is not supported; the camera model is pinhole with radial-tangential distortion");
  } else {
    throw InputError(where + " field 'distortion_model': unknown value '" + model +
                     "' (plumb_bob, or rational_polynomial with k4..k6 = 0)");
  }
}

}  // namespace

CameraModel readCameraYaml(const std::filesystem::path& path) {
  const YAML::Node y = loadYaml(path);
  const std::string f = "camera '" + path.string() + "'";
  CameraModel c;
  for (const char* key : {"image_width", "image_height", "camera_matrix", "distortion_coefficients"})
    if (!y[key]) throw InputError(f + ": missing field '" + key + "'");
  try {
    c.width = y["image_width"].as<int>();
    c.height = y["image_height"].as<int>();
  } catch (const YAML::Exception& e) {
    throw InputError(f + ": image_width/image_height: " + e.what());
  }
  const auto K = numbers(y["camera_matrix"], f + " field 'camera_matrix'", 9);
  if (K[1] != 0)
    throw InputError(f + " field 'camera_matrix': skew K[0][1] = " + numberText(K[1]) +
                     " is not zero; the camera model has no skew");
  const auto D = numbers(y["distortion_coefficients"], f + " field 'distortion_coefficients'", 0);
  checkDistortion(f, distortionModel(y, f), D);
  c.fx = K[0];
  c.fy = K[4];
  c.cx = K[2];
  c.cy = K[5];
  const auto d = [&](std::size_t i) { return i < D.size() ? D[i] : 0.0; };
  c.k1 = d(0);
  c.k2 = d(1);
  c.p1 = d(2);
  c.p2 = d(3);
  c.k3 = d(4);
  try {
    c.validate();
  } catch (const InputError& e) {
    throw InputError(f + ": " + e.what());
  }
  return c;
}

Eigen::Isometry3d readTransformYaml(const std::filesystem::path& path, const std::string& key) {
  const YAML::Node y = loadYaml(path);
  const std::string f = "extrinsic '" + path.string() + "' field '" + key + "'";
  if (!y[key]) throw InputError("extrinsic '" + path.string() + "': missing field '" + key + "'");
  auto m = numbers(y[key], f, 0);
  if (m.size() == 12) m.insert(m.end(), {0, 0, 0, 1});
  if (m.size() != 16) throw InputError(f + ": " + std::to_string(m.size()) + " numbers, expected 16 (4x4) or 12 (3x4)");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = m[std::size_t(r * 4 + c)];
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || std::abs(R.determinant() - 1) > 1e-3 ||
      M.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw InputError(f + ": not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Re-orthonormalise (published calibrations carry ~1e-4 rounding).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

}  // namespace thermomap::host
