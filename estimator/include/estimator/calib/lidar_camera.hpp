#pragma once
// Targetless LiDAR-camera extrinsics by edge alignment (after Yuan et al., "Pixel-level extrinsic
// self calibration of high resolution LiDAR and camera in targetless environments"): LiDAR edges
// where neighbouring voxel planes meet at a clear angle (plus depth-discontinuity and
// reflectivity edges), image edges by Canny refined to sub-pixel positions, each projected LiDAR
// edge point against the image edge line through its nearest edge points, weighted by the LiDAR
// noise model propagated to pixels, Levenberg-Marquardt over SE(3) with coarse-to-fine
// association thresholds. Works for visible and thermal cameras (temperature edges).
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/camera_model.hpp"
#include "core/image.hpp"

namespace thermomap::estimator {

struct LidarEdgeOptions {
  double voxelSize = 1.0;          // m
  int minVoxelPoints = 30;
  double planeThreshold = 0.03;    // m, RANSAC inlier distance
  int minPlanePoints = 20;
  int maxPlanesPerVoxel = 4;
  double minAngleDeg = 30, maxAngleDeg = 150;  // between intersecting planes
  double edgeStep = 0.02;          // m between edge samples
  double supportRadius = 0.25;     // m: plane points this close to the line support it
  double supportGap = 0.15;        // m: largest gap along the line still covered by a point
  double minEdgeLength = 0.2;      // m: shorter intersection runs are dropped
  // Also depth-discontinuity edges (object outlines) from a range image of the cloud around the
  // LiDAR origin: one cell per depthCellDeg, the nearest return per cell; the next filled cell
  // within depthMaxGapCells along azimuth or elevation much further away marks an outline.
  bool depthDiscontinuities = true;
  double depthCellDeg = 0.2;
  int depthMaxGapCells = 8;
  double minDepthJump = 0.3;            // m, and at least minRelativeDepthJump of the nearer range
  double minRelativeDepthJump = 0.1;
  double maxDepthEdgeRange = 40;        // m
  double depthLinkCells = 4;            // neighbourhood for the line check, in cells at the point's range
  int depthMinNeighbours = 4;
  // A single spinning scan (its points' elevations fall into separated rings): azimuth jumps are
  // found per ring between neighbouring returns, far ones beyond maxDepthEdgeRange included, and
  // every jump is placed half-way to the far neighbour (along the ring or to the next ring), the
  // outline's expected position, not at the near return up to one step inside the object; each
  // side of an outline gets its own line check (a thin trunk's two sides are no blob).
  bool ringEdges = true;
  // Reflectivity edges (lane paint, painted trunks, signs; printed or textured surfaces) where
  // the cloud has intensities: neighbouring cells of the same range image on one surface (range
  // within intensitySameSurface + 3%) whose intensities differ by at least minIntensityRatio and
  // minIntensityJump; the edge sample is their midpoint. A sparse spinning scan crosses a lane
  // line once per ring, so samples without neighbours on a line are kept, undirected. Used for
  // thermal cameras too: a change of material (glass in concrete) usually changes emissivity and
  // temperature as well (simulated hall, thermal: 0.025 deg / 1.7 cm without, 0.018 deg / 0.42 cm with).
  bool intensityEdges = true;
  double minIntensityRatio = 2.0, minIntensityJump = 25;
  double intensitySameSurface = 0.05;   // m
};

struct ImageEdgeOptions {
  // Canny's high threshold at the gradient magnitude that only the strongest strongFraction of
  // the pixels exceed (low = 0.4 high); autoThresholds = false uses cannyLow/cannyHigh.
  bool autoThresholds = true;
  double strongFraction = 0.04;
  double cannyLow = 60, cannyHigh = 150;  // on the 8-bit (normalised, slightly blurred) image
  // px, before Canny: visible (more pulls nearby edges apart, a bias) and thermal (on the
  // equalised grey; a wider blur keeps weak building outlines in one chain).
  double blurSigma = 0.7, thermalBlurSigma = 1.5;
  // px, before the sub-pixel peak (visible: on the grey Canny saw; thermal: on the raw
  // temperatures). Thermal: a temperature slope beside a step (a wall warmest at its top, cooling
  // downwards) moves the gradient peak off the step by about slope / step * sigma^2 (there:
  // towards the sky), and the lens has blurred enough already (simulator, plaza at the true
  // extrinsic: far edges 0.50 px towards the cold side with 1.5, 0.12 px with 0.3).
  double peakBlurSigma = 0.7, thermalPeakBlurSigma = 0.3;
  // Whole pixels the sub-pixel peak may climb along the gradient from Canny's pixel: Canny on
  // the equalised thermal grey can sit a pixel or more off the raw temperatures' crest.
  int maxPeakClimbPx = 2;
  int minContourPx = 60;                 // shorter contours are removed
};

struct LidarCameraOptions {
  LidarEdgeOptions lidar;
  ImageEdgeOptions image;
  bool thermal = false;  // temperature edges: 16-bit or float images normalised by percentiles
  // Coarse-to-fine association radii (px), one round of re-association and LM each.
  std::vector<double> thresholdsPx = {10, 5, 3, 2, 1.5, 1};
  int neighbours = 5;          // image edge pixels per local line
  double maxLineAngleDeg = 30;  // projected LiDAR edge vs image edge line
  double rangeNoise = 0.02;    // m (xi_d)
  double bearingNoiseDeg = 0.1;  // (xi_r)
  double pixelNoise = 0.5;     // px, image edge localisation
  // Coarse grid search over rotation (+-searchRangeDeg) as a second hypothesis beside the initial
  // guess; both are refined, the one with the most edge matches at the finest radius is kept.
  bool rotationSearch = true;
  double searchRangeDeg = 4, searchStepDeg = 1.0;
  // Compass search over rotation and translation on the distance-transform edge score (smoothed
  // at the step's scale in pixels), from these steps down to searchEndRotationDeg, before LM.
  bool coarseSearch = true;
  double searchStartRotationDeg = 1.0, searchStartTranslation = 0.04, searchEndRotationDeg = 0.05;
  bool searchTranslation = false;
  // Far edges barely feel the translation: at association radii above this it stays at the
  // initial guess (rotation first), below it both are refined.
  double fixTranslationAbovePx = 4;
  // Also refine from starts offset by this much along each camera axis and keep the solution
  // with the most edge matches at the finest radius (0: the single start only).
  double multiStartTranslation = 0;
  // Observability: the scene constrains every direction to at least this standard deviation.
  double maxStdRotationDeg = 0.2, maxStdTranslation = 0.02;
  int minMatches = 60;
  // Not observable either when another start's solution lies outside 3 allowed stds of the
  // winner and explains at least this fraction of its edge matches.
  double ambiguousMatchRatio = 0.8;
};

// One cloud (LiDAR frame, ideally accumulated and deskewed to the image time) and its image.
struct LidarCameraView {
  std::vector<Eigen::Vector3f> cloud;
  std::vector<float> intensity;  // per cloud point, or empty
  Image image;  // Gray8, Bgr8, Rgb8, BayerRggb8 (visible); Gray8, Gray16, Float32 (thermal)
};

// A 3D edge sample with its line direction (zero: undirected, e.g. an isolated reflectivity edge).
struct EdgePoint {
  Eigen::Vector3d point;
  Eigen::Vector3d direction;
};

struct LidarCameraResult {
  Eigen::Isometry3d T_camera_lidar = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // [rotation rad, translation m], camera frame
  Eigen::Matrix<double, 6, 1> informationEigenvalues = Eigen::Matrix<double, 6, 1>::Zero();  // normalised: >= 1 is observable
  double meanResidualPx = 0;
  int matches = 0;
  int lidarEdgePoints = 0;
  int imageEdgePixels = 0;
  bool observable = false;
  std::vector<std::string> weakDirections;  // "rotation about (..)", "translation along (..)"
};

std::vector<EdgePoint> extractLidarEdges(const std::vector<Eigen::Vector3f>& cloud, const LidarEdgeOptions& options);
// With reflectivity edges too (intensity per cloud point; empty: none).
std::vector<EdgePoint> extractLidarEdges(const std::vector<Eigen::Vector3f>& cloud, const std::vector<float>& intensity,
                                         const LidarEdgeOptions& options);
// Gray8 mask (255 on edges) of the same size as the image.
Image extractImageEdges(const Image& image, bool thermal, const ImageEdgeOptions& options);
// The same edge pixels at sub-pixel positions (gradient-magnitude peak across the edge).
std::vector<Eigen::Vector2d> extractImageEdgePoints(const Image& image, bool thermal, const ImageEdgeOptions& options,
                                                    Image* mask = nullptr);  // also the mask of extractImageEdges

// Throws InputError when there are no views, a cloud is empty or an image's size differs from the camera's.
LidarCameraResult calibrateLidarCamera(const std::vector<LidarCameraView>& views, const CameraModel& camera,
                                       const Eigen::Isometry3d& T_camera_lidar_init, const LidarCameraOptions& options);

// The photo (grey) with the cloud in faint green, image edges in blue and projected LiDAR edges
// from red (near) to yellow (far): Bgr8.
Image renderEdgeOverlay(const LidarCameraView& view, const CameraModel& camera, const Eigen::Isometry3d& T_camera_lidar,
                        const LidarCameraOptions& options);

}  // namespace thermomap::estimator
