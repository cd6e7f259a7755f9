#pragma once
// Strict YAML reading shared by the rig, scene and pipeline files (include it from .cpp files only): every key read is marked known and
// finish() rejects the rest, so a misspelt key is an error naming it, never a silent default.
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <set>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace thermomap {

// One YAML mapping with its dotted path; every read marks the key as known, and finish()
// rejects whatever is left, so a misspelt key never silently falls back to a default.
class Section {
 public:
  Section(const YAML::Node& node, std::string path, const std::string& source)
      : node_(node), path_(std::move(path)), source_(source) {
    if (!node_.IsMap()) fail(path_, "must be a mapping");
  }

  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw InputError(source_ + ": " + field + ": " + why);
  }
  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  template <class T>
  void read(const std::string& key, T& value) {
    known_.insert(key);
    const YAML::Node n = node_[key];
    if (!n) return;
    try {
      value = n.as<T>();
    } catch (const YAML::Exception&) {
      fail(field(key), "has a bad value '" + scalarText(n) + "' (line " + std::to_string(n.Mark().line + 1) + ")");
    }
  }

  // OpenCV FileStorage matrix: {rows: R, cols: C, data: [...]}; also accepts a plain list.
  std::vector<double> readMatrix(const std::string& key, int rows, int cols, std::vector<double> fallback) {
    known_.insert(key);
    const YAML::Node n = node_[key];
    if (!n) return fallback;
    YAML::Node data = n;
    if (n.IsMap()) {
      Section m(n, field(key), source_);
      int r = rows, c = cols;
      m.read("rows", r);
      m.read("cols", c);
      m.known_.insert("data");
      m.known_.insert("dt");
      m.finish();
      if (r * c != rows * cols) fail(field(key), "must be " + std::to_string(rows) + "x" + std::to_string(cols));
      data = n["data"];
    }
    if (!data || !data.IsSequence() || data.size() != static_cast<std::size_t>(rows * cols))
      fail(field(key), "needs " + std::to_string(rows * cols) + " numbers in data");
    std::vector<double> out;
    for (const YAML::Node& v : data) {
      try {
        out.push_back(v.as<double>());
      } catch (const YAML::Exception&) {
        fail(field(key), "has a non-numeric entry '" + scalarText(v) + "'");
      }
    }
    return out;
  }

  Eigen::Isometry3d readTransform(const std::string& key, const Eigen::Isometry3d& fallback) {
    Eigen::Matrix4d rowMajor = fallback.matrix().transpose();
    const std::vector<double> d =
        readMatrix(key, 4, 4, std::vector<double>(rowMajor.data(), rowMajor.data() + 16));
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = d[static_cast<std::size_t>(r * 4 + c)];
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) fail(field(key), "last row must be 0 0 0 1");
    const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() <= 0)
      fail(field(key), "rotation part is not orthonormal with det +1");
    Eigen::Isometry3d T;
    T.matrix() = m;
    return T;
  }

  Section child(const std::string& key) {
    known_.insert(key);
    return Section(node_[key], field(key), source_);
  }
  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }

  // A sequence of mappings, each a Section named "key[i]".
  std::vector<Section> list(const std::string& key) {
    known_.insert(key);
    std::vector<Section> out;
    const YAML::Node n = node_[key];
    if (!n) return out;
    if (!n.IsSequence()) fail(field(key), "must be a list");
    for (std::size_t i = 0; i < n.size(); ++i) out.emplace_back(n[i], field(key) + "[" + std::to_string(i) + "]", source_);
    return out;
  }

  Eigen::Vector3d readVector3(const std::string& key, const Eigen::Vector3d& fallback) {
    const std::vector<double> v = readMatrix(key, 1, 3, {fallback.x(), fallback.y(), fallback.z()});
    return {v[0], v[1], v[2]};
  }

  void finish() const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (!known_.count(key)) fail(field(key), "unknown key");
    }
  }

 private:
  static std::string scalarText(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : "<not a scalar>"; }

  YAML::Node node_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> known_;
};

}  // namespace thermomap
