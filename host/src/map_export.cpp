#include "host/map_export.hpp"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTypeUInt32Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include "core/error.hpp"

namespace thermomap::host {

namespace {

std::filesystem::path tempPath(const std::filesystem::path& path) {
  return path.parent_path() / (path.filename().string() + ".tmp" + std::to_string(::getpid()));
}

// Writes through `write` into a temporary file beside `path`, then renames it into place.
void atomicWrite(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write) {
  const auto tmp = tempPath(path);
  try {
    write(tmp);
    std::filesystem::rename(tmp, path);
  } catch (const std::filesystem::filesystem_error& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError("cannot write '" + path.string() + "': " + e.code().message());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

void writeBytes(const std::filesystem::path& tmp, const std::filesystem::path& path, const std::string& header,
                const std::vector<char>& body) {
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError("cannot write '" + path.string() + "': cannot create " + tmp.string());
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
  out.close();
  if (!out) throw InputError("cannot write '" + path.string() + "': write failed (disk full?)");
}

template <class T>
void put(std::vector<char>& out, T v) {
  static_assert(std::endian::native == std::endian::little);
  const auto* b = reinterpret_cast<const char*>(&v);
  out.insert(out.end(), b, b + sizeof(T));
}

// The `coloured` property goes into files whose points know it; maps built without it (e.g. an
// intensity map) keep the layout they had, and readers of either keep guessing from the colour.
bool knowsRgbSamples(const std::vector<MapPoint>& points) {
  return std::any_of(points.begin(), points.end(), [](const MapPoint& p) { return p.rgbSampled.has_value(); });
}

std::string extensionOf(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

std::vector<MapPoint> compactMap(const std::vector<gpu::VoxelRecord>& voxels, double voxelSize) {
  std::vector<MapPoint> out;
  out.reserve(voxels.size());
  for (const gpu::VoxelRecord& v : voxels) {
    if (v.geo.x == 0) continue;
    MapPoint p;
    p.position = glm::vec3(v.centroid(voxelSize));
    p.rgb = v.rgb();
    p.rgbSampled = v.coloured();
    p.temperature = static_cast<float>(v.temperatureMean());
    p.temperatureStd = static_cast<float>(v.temperatureStd());
    p.temperatureMin = static_cast<float>(v.temperatureMin());
    p.temperatureMax = static_cast<float>(v.temperatureMax());
    p.hotProbability = static_cast<float>(v.hotProbability());
    p.observations = v.extra.w;
    p.points = v.geo.x;
    p.thermalSamples = v.temp.x;
    p.firstMs = v.firstMs();
    p.lastMs = v.lastMs();
    out.push_back(p);
  }
  return out;
}

void writePly(const std::filesystem::path& path, const std::vector<MapPoint>& points) { writePly(path, points, {}); }

void writePly(const std::filesystem::path& path, const std::vector<MapPoint>& points, const std::string& scalarName,
              const std::vector<float>& values) {
  writePly(path, points, {ScalarField{scalarName, values}});
}

void writePly(const std::filesystem::path& path, const std::vector<MapPoint>& points, const std::vector<ScalarField>& scalars) {
  for (const ScalarField& s : scalars)
    if (s.second.size() != points.size())
      throw InputError("cannot write '" + path.string() + "': " + std::to_string(s.second.size()) + " values of '" +
                       s.first + "' for " + std::to_string(points.size()) + " points");
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\ncomment thermomap voxel map (one vertex per voxel centroid)\n"
    << "element vertex " << points.size() << "\n"
    << "property float x\nproperty float y\nproperty float z\n"
    << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    << "property float temperature\nproperty float temperature_std\nproperty float temperature_min\n"
    << "property float temperature_max\nproperty float hot_probability\n"
    << "property uint observations\nproperty uint points\n";
  const bool withColoured = knowsRgbSamples(points);
  if (withColoured) h << "property uchar coloured\n";
  for (const ScalarField& s : scalars) h << "property float " << s.first << "\n";
  h << "end_header\n";
  std::vector<char> body;
  body.reserve(points.size() * (44 + 4 * scalars.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    put(body, p.position.x);
    put(body, p.position.y);
    put(body, p.position.z);
    put(body, p.rgb.x);
    put(body, p.rgb.y);
    put(body, p.rgb.z);
    put(body, p.temperature);
    put(body, p.temperatureStd);
    put(body, p.temperatureMin);
    put(body, p.temperatureMax);
    put(body, p.hotProbability);
    put(body, p.observations);
    put(body, p.points);
    if (withColoured) put(body, std::uint8_t{p.coloured()});
    for (const ScalarField& s : scalars) put(body, s.second[i]);
  }
  atomicWrite(path, [&](const std::filesystem::path& tmp) { writeBytes(tmp, path, h.str(), body); });
}

void writePcd(const std::filesystem::path& path, const std::vector<MapPoint>& points) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
    << "FIELDS x y z rgb temperature temperature_std hot_probability observations\n"
    << "SIZE 4 4 4 4 4 4 4 4\nTYPE F F F U F F F U\nCOUNT 1 1 1 1 1 1 1 1\n"
    << "WIDTH " << points.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points.size()
    << "\nDATA binary\n";
  std::vector<char> body;
  body.reserve(points.size() * 32);
  for (const MapPoint& p : points) {
    put(body, p.position.x);
    put(body, p.position.y);
    put(body, p.position.z);
    put(body, (std::uint32_t(p.rgb.x) << 16) | (std::uint32_t(p.rgb.y) << 8) | std::uint32_t(p.rgb.z));
    put(body, p.temperature);
    put(body, p.temperatureStd);
    put(body, p.hotProbability);
    put(body, p.observations);
  }
  atomicWrite(path, [&](const std::filesystem::path& tmp) { writeBytes(tmp, path, h.str(), body); });
}

void writeVtp(const std::filesystem::path& path, const std::vector<MapPoint>& points) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(points.size()));
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetName("RGB");
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(static_cast<vtkIdType>(points.size()));
  const auto floats = [&](const char* name) {
    vtkNew<vtkFloatArray> a;
    a->SetName(name);
    a->SetNumberOfTuples(static_cast<vtkIdType>(points.size()));
    return a;
  };
  auto temperature = floats("temperature"), stddev = floats("temperature_std"), hot = floats("hot_probability");
  vtkNew<vtkTypeUInt32Array> obs;
  obs->SetName("observations");
  obs->SetNumberOfTuples(static_cast<vtkIdType>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    const auto id = static_cast<vtkIdType>(i);
    pts->SetPoint(id, p.position.x, p.position.y, p.position.z);
    verts->InsertNextCell(1, &id);
    const unsigned char c[3] = {p.rgb.x, p.rgb.y, p.rgb.z};
    rgb->SetTypedTuple(id, c);
    temperature->SetValue(id, p.temperature);
    stddev->SetValue(id, p.temperatureStd);
    hot->SetValue(id, p.hotProbability);
    obs->SetValue(id, p.observations);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetVerts(verts);
  poly->GetPointData()->AddArray(rgb);
  poly->GetPointData()->SetScalars(rgb);
  poly->GetPointData()->AddArray(temperature);
  poly->GetPointData()->AddArray(stddev);
  poly->GetPointData()->AddArray(hot);
  poly->GetPointData()->AddArray(obs);
  atomicWrite(path, [&](const std::filesystem::path& tmp) {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetFileName(tmp.c_str());
    writer->SetInputData(poly);
    writer->SetDataModeToBinary();
    if (writer->Write() != 1) throw InputError("cannot write '" + path.string() + "': vtkXMLPolyDataWriter failed");
  });
}

void writeMap(const std::filesystem::path& path, const std::vector<MapPoint>& points) {
  const std::string e = extensionOf(path);
  if (e == ".ply") writePly(path, points);
  else if (e == ".pcd") writePcd(path, points);
  else if (e == ".vtp") writeVtp(path, points);
  else throw InputError("map output '" + path.string() + "': unknown extension (use .ply, .pcd or .vtp)");
}

}  // namespace thermomap::host
