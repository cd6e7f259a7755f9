#pragma once
// The run's products turned upright. The odometry builds its map in the frame of its first
// pose, tilted by the accelerometer bias over g, and estimates gravity in that frame as the rig
// turns (PoseSource::levelling). One rotation about the frame's origin by the final estimate
// levels the map, its anomalies and the trajectory together, so they stay consistent.
#include <Eigen/Core>
#include <vector>

#include "core/trajectory.hpp"
#include "host/anomalies.hpp"
#include "host/map_point.hpp"

namespace thermomap::host {

void levelPoints(const Eigen::Matrix3d& R_G_W, std::vector<MapPoint>& points);
// Centroids rotated, boxes grown around the rotated corners.
void levelAnomalies(const Eigen::Matrix3d& R_G_W, std::vector<Anomaly>& anomalies);
Trajectory levelled(const Eigen::Matrix3d& R_G_W, const Trajectory& T_W_I);

}  // namespace thermomap::host
