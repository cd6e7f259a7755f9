#include "host/map_export.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cstring>
#include <limits>
#include <ostream>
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

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/ply.hpp"
#include "ply_vertices.hpp"

namespace thermomap::host {

namespace {

// The `coloured` property goes into files whose points know it; maps built without it (e.g. an
// intensity map) keep the layout they had, and readers of either keep guessing from the colour.
bool knowsRgbSamples(const std::vector<MapPoint>& points) {
  return std::any_of(points.begin(), points.end(), [](const MapPoint& p) { return p.rgbSampled.has_value(); });
}

// The map PLY's header: the vertex properties in the order docs/formats.md gives them.
ply::Header mapHeader(std::size_t count, bool withColoured, const std::vector<ScalarField>& scalars) {
  using ply::Type;
  ply::Element vertex{"vertex", count, {}};
  const auto add = [&](const std::string& name, Type type) { vertex.properties.push_back({name, type, std::nullopt}); };
  for (const char* name : {"x", "y", "z"}) add(name, Type::Float32);
  for (const char* name : {"red", "green", "blue"}) add(name, Type::UInt8);
  for (const char* name : {"temperature", "temperature_std", "temperature_min", "temperature_max",
                           "apparent_temperature", "hot_probability"})
    add(name, Type::Float32);
  add("observations", Type::UInt32);
  add("points", Type::UInt32);
  if (withColoured) add("coloured", Type::UInt8);
  for (const ScalarField& s : scalars) add(s.first, Type::Float32);
  return {ply::Format::BinaryLittleEndian, {"thermomap voxel map (one vertex per voxel centroid)"}, {vertex}};
}

void putPlyRow(ply::RowWriter& w, const MapPoint& p, bool withColoured) {
  w.put(p.position.x).put(p.position.y).put(p.position.z).put(p.rgb.x).put(p.rgb.y).put(p.rgb.z);
  w.put(p.temperature).put(p.temperatureStd).put(p.temperatureMin).put(p.temperatureMax);
  w.put(p.apparentTemperature).put(p.hotProbability);
  w.put(p.observations).put(p.points);
  if (withColoured) w.put(p.coloured() ? 1 : 0);
}

std::string pcdHeader(std::size_t count) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
    << "FIELDS x y z rgb temperature temperature_std apparent_temperature hot_probability observations\n"
    << "SIZE 4 4 4 4 4 4 4 4 4\nTYPE F F F U F F F F U\nCOUNT 1 1 1 1 1 1 1 1 1\n"
    << "WIDTH " << count << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << count << "\nDATA binary\n";
  return h.str();
}

// One PCD row: 36 bytes, FIELDS as pcdHeader gives them.
constexpr std::size_t kPcdRowBytes = 36;
void putPcdRow(char* row, const MapPoint& p) {
  static_assert(std::endian::native == std::endian::little);
  const std::uint32_t rgb = (std::uint32_t(p.rgb.x) << 16) | (std::uint32_t(p.rgb.y) << 8) | std::uint32_t(p.rgb.z);
  const float f[8] = {p.position.x, p.position.y, p.position.z, 0.0f, p.temperature, p.temperatureStd,
                      p.apparentTemperature, p.hotProbability};
  std::memcpy(row, f, 12);
  std::memcpy(row + 12, &rgb, 4);
  std::memcpy(row + 16, f + 4, 16);
  std::memcpy(row + 32, &p.observations, 4);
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
    p.apparentTemperature = p.temperature;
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
  const bool withColoured = knowsRgbSamples(points);
  ply::write(path, mapHeader(points.size(), withColoured, scalars), [&](ply::RowWriter& w) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      putPlyRow(w, points[i], withColoured);
      for (const ScalarField& s : scalars) w.put(s.second[i]);
    }
  });
}

void writePcd(const std::filesystem::path& path, const std::vector<MapPoint>& points) {
  writeMapStreamed(path, points.size(), knowsRgbSamples(points), [&](const std::function<void(const MapPoint&)>& visit) {
    for (const MapPoint& p : points) visit(p);
  });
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
  auto apparent = floats("apparent_temperature");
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
    apparent->SetValue(id, p.apparentTemperature);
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
  poly->GetPointData()->AddArray(apparent);
  poly->GetPointData()->AddArray(hot);
  poly->GetPointData()->AddArray(obs);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->WriteToOutputStringOn();
  writer->SetInputData(poly);
  writer->SetDataModeToBinary();
  if (writer->Write() != 1) throw InputError("cannot write '" + path.string() + "': vtkXMLPolyDataWriter failed");
  const std::string text = writer->GetOutputString();
  writeFileAtomically(path.string(), [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

void writeMapStreamed(const std::filesystem::path& path, std::size_t count, bool withColoured, const PointVisitor& points) {
  const std::string e = extensionOf(path);
  const auto checkCount = [&](std::size_t visited) {
    if (visited != count)
      throw InputError("cannot write '" + path.string() + "': " + std::to_string(visited) + " points for a header of " +
                       std::to_string(count));
  };
  if (e == ".ply") {
    ply::write(path, mapHeader(count, withColoured, {}), [&](ply::RowWriter& w) {
      std::size_t n = 0;
      points([&](const MapPoint& p) {
        if (n++ < count) putPlyRow(w, p, withColoured);
      });
      checkCount(n);
    });
  } else if (e == ".pcd") {
    const std::string header = pcdHeader(count);
    writeFileAtomically(path.string(), [&](std::ostream& out) {
      out.write(header.data(), static_cast<std::streamsize>(header.size()));
      char row[kPcdRowBytes];
      std::size_t n = 0;
      points([&](const MapPoint& p) {
        putPcdRow(row, p);
        if (n++ < count) out.write(row, std::streamsize(kPcdRowBytes));
      });
      checkCount(n);
    });
  } else if (e == ".vtp") {
    std::vector<MapPoint> all;
    all.reserve(count);
    points([&](const MapPoint& p) { all.push_back(p); });
    checkCount(all.size());
    writeVtp(path, all);
  } else {
    throw InputError("map output '" + path.string() + "': unknown extension (use .ply, .pcd or .vtp)");
  }
}

void writeMap(const std::filesystem::path& path, const std::vector<MapPoint>& points) {
  const std::string e = extensionOf(path);
  if (e == ".ply") writePly(path, points);
  else if (e == ".pcd") writePcd(path, points);
  else if (e == ".vtp") writeVtp(path, points);
  else throw InputError("map output '" + path.string() + "': unknown extension (use .ply, .pcd or .vtp)");
}

std::vector<MapPoint> readMapPly(const std::filesystem::path& path) {
  const PlyVertices v = readPlyVertices(path);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto col = [&](const char* name, std::size_t i, double fallback) {
    const auto* c = v.find(name);
    return c ? (*c)[i] : fallback;
  };
  std::vector<MapPoint> out(v.count);
  for (std::size_t i = 0; i < v.count; ++i) {
    MapPoint& p = out[i];
    p.position = {float(col("x", i, 0)), float(col("y", i, 0)), float(col("z", i, 0))};
    p.rgb = {std::uint8_t(col("red", i, 0)), std::uint8_t(col("green", i, 0)), std::uint8_t(col("blue", i, 0))};
    p.temperature = float(col("temperature", i, nan));
    p.temperatureStd = float(col("temperature_std", i, nan));
    p.temperatureMin = float(col("temperature_min", i, nan));
    p.temperatureMax = float(col("temperature_max", i, nan));
    // Maps written before the surface temperature carry the camera's reading as `temperature`.
    p.apparentTemperature = float(col("apparent_temperature", i, p.temperature));
    p.hotProbability = float(col("hot_probability", i, 0));
    p.observations = std::uint32_t(col("observations", i, 0));
    p.points = std::uint32_t(col("points", i, 1));
    if (const auto* c = v.find("coloured")) p.rgbSampled = (*c)[i] != 0;
  }
  return out;
}

}  // namespace thermomap::host
