#pragma once
// Point clouds and cameras from files, for `thermomap colourise`.
//   .pcd  PCD v0.7, DATA ascii, binary or binary_compressed (LZF, decoded here); fields x y z
//         (F4/F8) and optional intensity
//   .ply  ascii or binary little/big-endian, vertex x y z (+ intensity)
//   .bin  KITTI velodyne: float32 x y z intensity per point
// A point count in a header (POINTS, element vertex) is checked against the data in the file
// before anything of that size is allocated; running out of memory names the file too.
// Camera YAML: OpenCV FileStorage (image_width, image_height, camera_matrix and
// distortion_coefficients as !!opencv-matrix) or ROS camera_info (the same names, matrices as
// rows/cols/data maps, distortion_model plumb_bob or absent; rational_polynomial only with
// k4 = k5 = k6 = 0; equidistant/fisheye and other models, and a non-zero skew, are errors, since
// CameraModel is pinhole radial-tangential). Extrinsic YAML: T_camera_lidar as a 4x4
// (opencv-matrix, rows/cols/data map, 16 numbers or 4 rows of 4). Errors are InputError naming
// the file and the field.
#include <Eigen/Geometry>
#include <filesystem>
#include <glm/vec4.hpp>
#include <string>
#include <vector>

#include "core/camera_model.hpp"

namespace thermomap::host {

// x y z intensity (0 where the file has none).
std::vector<glm::vec4> readCloud(const std::filesystem::path& path);

// LZF (liblzf format, as PCD binary_compressed uses): throws InputError on corrupt data.
std::vector<std::uint8_t> lzfDecompress(const std::uint8_t* data, std::size_t size, std::size_t expected);

CameraModel readCameraYaml(const std::filesystem::path& path);
// The 4x4 under `key` (default T_camera_lidar), checked to be rigid.
Eigen::Isometry3d readTransformYaml(const std::filesystem::path& path, const std::string& key = "T_camera_lidar");

}  // namespace thermomap::host
