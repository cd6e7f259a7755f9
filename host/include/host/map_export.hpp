#pragma once
// The voxel map as a point cloud file: one point per voxel at its centroid. Formats by extension:
//   .ply  binary little-endian; vertex properties float x y z, uchar red green blue, float
//         temperature temperature_std temperature_min temperature_max apparent_temperature
//         hot_probability,
//         uint observations points (CloudCompare and Open3D read these names as scalar fields),
//         then uchar coloured (1: the voxel has an RGB sample, 0: none, e.g. seen only by the
//         thermal camera) where the points know it (MapPoint::rgbSampled; every compactMap map)
//   .pcd  PCD v0.7 DATA binary; FIELDS x y z rgb temperature temperature_std apparent_temperature
//         hot_probability observations (rgb packed 0x00RRGGBB as PCL's PointXYZRGB reads it)
//   .vtp  VTK XML PolyData (vtkXMLPolyDataWriter), one vertex cell per point; point data "RGB"
//         (uchar x3), temperature, temperature_std, apparent_temperature, hot_probability, observations
// Temperatures are degrees C, NaN for voxels without a temperature sample: `temperature` the
// surface temperature (MapPoint), `apparent_temperature` the camera's reading. Files are written to
// a temporary name in the same folder and renamed, so a reader never sees a partial file.
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "gpu/voxel_map.hpp"
#include "host/map_point.hpp"

namespace thermomap::host {

// One point per voxel (the store included when given GpuVoxelMap::download()), temperatures as
// the camera read them (host/surface_temperature.hpp turns them into surface temperatures).
std::vector<MapPoint> compactMap(const std::vector<gpu::VoxelRecord>& voxels, double voxelSize);

void writePly(const std::filesystem::path& path, const std::vector<MapPoint>& points);
// writePly with more float vertex properties (CloudCompare's scalar fields): name, one value per point.
using ScalarField = std::pair<std::string, std::vector<float>>;
void writePly(const std::filesystem::path& path, const std::vector<MapPoint>& points, const std::vector<ScalarField>& scalars);
void writePly(const std::filesystem::path& path, const std::vector<MapPoint>& points, const std::string& scalarName,
              const std::vector<float>& values);
void writePcd(const std::filesystem::path& path, const std::vector<MapPoint>& points);
void writeVtp(const std::filesystem::path& path, const std::vector<MapPoint>& points);
// By extension (.ply, .pcd, .vtp); InputError for any other.
void writeMap(const std::filesystem::path& path, const std::vector<MapPoint>& points);
// The same files from `count` points that `points` hands to its visitor in order, for a map too
// large to hold: PLY and PCD rows are written as they come (VTK's VTP writer holds them all).
using PointVisitor = std::function<void(const std::function<void(const MapPoint&)>&)>;
void writeMapStreamed(const std::filesystem::path& path, std::size_t count, bool withColoured, const PointVisitor& points);

// Reads a PLY written by writePly (or any PLY whose vertices have x y z; missing fields are 0,
// missing temperatures NaN, apparent_temperature the file's temperature where it has none,
// rgbSampled from `coloured` where the file has it, else unknown).
// InputError naming the file and what is wrong.
std::vector<MapPoint> readMapPly(const std::filesystem::path& path);

}  // namespace thermomap::host
