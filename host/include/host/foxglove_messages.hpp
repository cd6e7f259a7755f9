#pragma once
// The live server's channels and their messages, JSON-encoded Foxglove schemas (bytes as base64,
// as Foxglove's JSON encoding has them): the map as foxglove.PointCloud (x y z float32,
// temperature float32 degrees C (NaN: none), hot_probability float32, red green blue uint8, one
// pad byte: 24 bytes a point), the anomalies as foxglove.SceneUpdate (a box and a label each),
// the trajectory as foxglove.PosesInFrame, the rig as foxglove.FrameTransform, the fused image as
// foxglove.CompressedImage, and the run's figures as thermomap.Stats.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "core/trajectory.hpp"
#include "host/anomalies.hpp"
#include "host/live_server.hpp"
#include "host/map_point.hpp"

namespace thermomap::host::live {

enum Channel : std::uint32_t { kMap = 1, kAnomalies = 2, kTrajectory = 3, kRig = 4, kFusedImage = 5, kStats = 6 };
inline constexpr std::uint32_t kPointStride = 24;

std::vector<LiveChannel> channels();

// The points as messages of at most maxPoints each.
std::vector<std::string> pointClouds(const std::vector<MapPoint>& points, std::uint64_t stampNs, std::size_t maxPoints);
std::string sceneUpdate(const std::vector<Anomaly>& anomalies, std::uint64_t stampNs);
std::string posesInFrame(const Trajectory& trajectory, std::uint64_t stampNs);
std::string frameTransform(const Eigen::Isometry3d& T_map_rig, std::uint64_t stampNs);
std::string compressedImage(const std::vector<std::uint8_t>& jpeg, std::uint64_t stampNs);

std::string base64(const std::uint8_t* data, std::size_t size);

}  // namespace thermomap::host::live
