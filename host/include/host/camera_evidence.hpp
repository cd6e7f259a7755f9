#pragma once
// Camera evidence of anomalies: while the map is built, the frame that saw each anomaly candidate
// best is kept, cropped around it, so that the report can show what the thermal and visible
// cameras saw (and the spot temperature the thermal camera read there).
//
// Candidates, per thermal frame: the latest scan's points in the thermal view sample the frame
// (apparent degrees C); in cells of cellM their mean is compared with the cells of the same
// surface within a metre (normals within 25 deg, planes within 0.15 m). A cell hotK above their
// upper quartile is hot, coldK below their lower quartile cold (a sun-shade edge is neither);
// touching cells are one frame candidate. Candidates of one kind closer than matchM across
// frames are one; at most maxCandidates are followed (a stronger one replaces the weakest).
// Views: a frame scores a candidate by how frontal (|cos| of the view ray to its normal), how close
// (1 / max(distance, 2 m); nearer than minDistanceM it is out of focus and scores 0) and how
// central (1 - r^2 / 2, r the offset from the image centre over the half size) it saw it, with
// its whole box in view. A better score (by 5 %) replaces the kept view: crops of the thermal
// frame (at most maxThermalPixels, downscaled beyond) and of the visible frame (maxRgbPixels)
// around the box grown by a metre of context. Memory: at most maxCandidates views.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "core/image.hpp"
#include "core/rig.hpp"
#include "host/anomalies.hpp"
#include "host/evidence_config.hpp"
#include "host/map_point.hpp"

namespace thermomap::host {

// One camera's crop: its pixels, where it lies in the frame and at what scale (crop = (frame -
// origin) * scale).
struct CameraCrop {
  cv::Mat pixels;  // thermal: CV_32F apparent degrees C; visible: CV_8UC3 RGB
  cv::Point2d origin;
  double scale = 1;
  Eigen::Isometry3d T_W_cam = Eigen::Isometry3d::Identity();
  CameraModel model;
  double maxRadius2 = 0;  // model.maxNormalizedRadius2()
};

struct KeptView {
  std::uint64_t frame = 0;  // thermal frames looked at before it
  Nanoseconds stamp = 0;
  double score = 0;
  CameraCrop thermal;
  std::optional<CameraCrop> rgb;  // none for a frame without its visible partner
  std::size_t bytes() const;
};

struct EvidenceCandidate {
  bool hot = true;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  double contrastK = 0;
  std::optional<KeptView> view;
};

class EvidenceKeeper {
 public:
  EvidenceKeeper(const Rig& rig, EvidenceConfig config = {});
  // A frame with its thermal image, its visible partner if any, the rig's IMU pose at its time and
  // the latest scan's points in the world frame.
  void observe(Nanoseconds stamp, const Image& thermal, const Image* rgb, const Eigen::Isometry3d& T_W_I,
               std::span<const glm::vec4> pointsW);
  const std::vector<EvidenceCandidate>& candidates() const { return candidates_; }
  std::size_t bytes() const;  // the kept views' pixels
  std::size_t peakBytes() const { return peakBytes_; }
  std::uint64_t framesLooked() const { return looked_; }
  std::uint64_t viewsReplaced() const { return replaced_; }

 private:
  void consider(EvidenceCandidate& c, Nanoseconds stamp, const cv::Mat& celsius, const Image* rgb,
                const Eigen::Isometry3d& T_W_T, const Eigen::Isometry3d& T_W_C);
  void merge(const EvidenceCandidate& seen);
  Rig rig_;
  EvidenceConfig config_;
  Eigen::Isometry3d T_I_T_, T_I_C_;
  double thermalMaxR2_, rgbMaxR2_;
  std::vector<EvidenceCandidate> candidates_;
  std::uint64_t thermalFrames_ = 0, looked_ = 0, replaced_ = 0;
  std::size_t peakBytes_ = 0;
};

// The pictures of one anomaly from the kept view that sees it best (its box in the crop): the
// thermal crop in the ironbow colours of its range and the visible crop, each with the anomaly's
// voxels outlined and its spot temperature (the hottest apparent degrees C inside the outline, the
// coldest for a cold anomaly) written beside it.
struct AnomalyEvidence {
  int id = 0;
  std::uint64_t frame = 0;
  Nanoseconds stamp = 0;
  Eigen::Isometry3d T_W_T = Eigen::Isometry3d::Identity();  // the thermal camera, world frame
  double distanceM = 0, incidenceDeg = 0, spotC = 0;
  cv::Mat thermalRgb, visibleRgb;  // CV_8UC3 RGB; visibleRgb empty without a visible crop
};

// anomalies, points and anomalyOf in the frame the keeper saw (the map's W).
std::vector<AnomalyEvidence> anomalyEvidence(const EvidenceKeeper& keeper, const std::vector<Anomaly>& anomalies,
                                             const std::vector<MapPoint>& points, const std::vector<int>& anomalyOf);

}  // namespace thermomap::host
