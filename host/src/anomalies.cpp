#include "host/anomalies.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "core/error.hpp"
#include "drivers/atomic_file.hpp"

namespace thermomap::host {
namespace {

struct CellHash {
  std::size_t operator()(const glm::ivec3& c) const {
    return std::size_t(c.x) * 73856093u ^ std::size_t(c.y) * 19349663u ^ std::size_t(c.z) * 83492791u;
  }
};

// Per voxel index: hot, cold, or neither; plus the surroundings' mean for cold voxels.
struct Classified {
  std::vector<char> hot, cold;
  std::vector<double> surrounding;
};

Classified classify(const std::vector<gpu::VoxelRecord>& voxels, double voxelSize, const AnomalyConfig& c) {
  Classified out{std::vector<char>(voxels.size(), 0), std::vector<char>(voxels.size(), 0),
                 std::vector<double>(voxels.size(), 0.0)};
  // Surroundings from a coarse grid of cells of coldRadius: sums of the observed voxels' means,
  // read over the 27 cells around a voxel (a box of 3 cells, centred near the voxel).
  std::unordered_map<glm::ivec3, std::pair<double, int>, CellHash> cells;
  const double cell = c.coldRadius;
  auto cellOf = [&](const glm::dvec3& p) {
    return glm::ivec3(int(std::floor(p.x / cell)), int(std::floor(p.y / cell)), int(std::floor(p.z / cell)));
  };
  std::vector<glm::dvec3> centres(voxels.size());
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    const gpu::VoxelRecord& v = voxels[i];
    centres[i] = v.centroid(voxelSize);
    if (v.temp.x < std::uint32_t(c.minObservations)) continue;
    auto& s = cells[cellOf(centres[i])];
    s.first += v.temperatureMean();
    s.second += 1;
  }
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    const gpu::VoxelRecord& v = voxels[i];
    if (v.temp.x < std::uint32_t(c.minObservations)) continue;
    const glm::ivec3 k = cellOf(centres[i]);
    double sum = 0;
    int n = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells.find(k + glm::ivec3(dx, dy, dz));
          if (it != cells.end()) {
            sum += it->second.first;
            n += it->second.second;
          }
        }
    if (n < 27) continue;  // too little context to call anything hot or cold
    out.surrounding[i] = sum / n;
    out.hot[i] = v.hotProbability() >= c.hotProbability && v.temperatureMean() >= out.surrounding[i] + c.hotDeltaK;
    out.cold[i] = !out.hot[i] && v.temperatureMean() <= out.surrounding[i] - c.coldDeltaK;
  }
  return out;
}

// 26-connected components over the voxels flagged in `flag`, as lists of voxel indices.
std::vector<std::vector<std::size_t>> clusters(const std::vector<gpu::VoxelRecord>& voxels, const std::vector<char>& flag) {
  std::unordered_map<glm::ivec3, std::size_t, CellHash> index;
  for (std::size_t i = 0; i < voxels.size(); ++i)
    if (flag[i]) index[gpu::unpackVoxelKey(voxels[i].key)] = i;
  std::vector<std::vector<std::size_t>> out;
  std::vector<char> seen(voxels.size(), 0);
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    if (!flag[i] || seen[i]) continue;
    std::vector<std::size_t> members{i};
    seen[i] = 1;
    for (std::size_t head = 0; head < members.size(); ++head) {
      const glm::ivec3 k = gpu::unpackVoxelKey(voxels[members[head]].key);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto it = index.find(k + glm::ivec3(dx, dy, dz));
            if (it != index.end() && !seen[it->second]) {
              seen[it->second] = 1;
              members.push_back(it->second);
            }
          }
    }
    out.push_back(std::move(members));
  }
  return out;
}

}  // namespace

std::vector<Anomaly> findAnomalies(const std::vector<gpu::VoxelRecord>& voxels, double voxelSize, const AnomalyConfig& c) {
  const Classified k = classify(voxels, voxelSize, c);
  std::vector<Anomaly> out;
  for (const char* kind : {"hot", "cold"}) {
    const bool hot = std::string(kind) == "hot";
    for (const std::vector<std::size_t>& members : clusters(voxels, hot ? k.hot : k.cold)) {
      if (int(members.size()) < c.minVoxels) continue;
      Anomaly a;
      a.kind = kind;
      a.voxels = int(members.size());
      a.boxMin = Eigen::Vector3d::Constant(1e300);
      a.boxMax = Eigen::Vector3d::Constant(-1e300);
      a.maxC = hot ? -1e300 : 1e300;
      double sumT = 0, sumSurround = 0;
      std::uint32_t first = ~0u, last = 0;
      for (std::size_t i : members) {
        const gpu::VoxelRecord& v = voxels[i];
        const glm::dvec3 g = v.centroid(voxelSize);
        const Eigen::Vector3d p(g.x, g.y, g.z);
        a.centroid += p;
        a.boxMin = a.boxMin.cwiseMin(p);
        a.boxMax = a.boxMax.cwiseMax(p);
        const double t = v.temperatureMean();
        sumT += t;
        sumSurround += k.surrounding[i];
        a.maxC = hot ? std::max(a.maxC, v.temperatureMax()) : std::min(a.maxC, t);
        a.views = std::max(a.views, int(v.temp.x));
        first = std::min(first, v.firstMs());
        last = std::max(last, v.lastMs());
      }
      const double n = double(members.size());
      a.centroid /= n;
      a.meanC = sumT / n;
      a.surroundingC = sumSurround / n;
      a.areaM2 = n * voxelSize * voxelSize;
      a.firstSeenS = first == ~0u ? 0 : first * 1e-3;
      a.lastSeenS = last * 1e-3;
      out.push_back(a);
    }
  }
  // Largest first within each kind; ids from 1.
  std::stable_sort(out.begin(), out.end(), [](const Anomaly& a, const Anomaly& b) {
    return a.kind != b.kind ? a.kind == "hot" : a.voxels > b.voxels;
  });
  for (std::size_t i = 0; i < out.size(); ++i) out[i].id = int(i + 1);
  return out;
}

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d vec(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

void writeAnomaliesJson(const std::filesystem::path& path, const std::vector<Anomaly>& anomalies) {
  nlohmann::json list = nlohmann::json::array();
  for (const Anomaly& a : anomalies)
    list.push_back({{"id", a.id}, {"kind", a.kind}, {"centroid", vec(a.centroid)}, {"bbox_min", vec(a.boxMin)},
                    {"bbox_max", vec(a.boxMax)}, {"area_m2", a.areaM2}, {"max_temperature_C", number(a.maxC)},
                    {"mean_temperature_C", number(a.meanC)}, {"surrounding_temperature_C", number(a.surroundingC)},
                    {"voxels", a.voxels}, {"views", a.views}, {"first_seen_s", a.firstSeenS},
                    {"last_seen_s", a.lastSeenS}});
  const nlohmann::json doc = {{"frame", "W"}, {"anomalies", list}};
  drivers::writeFileAtomically(path.string(), [&](std::ostream& out) { out << doc.dump(2) << "\n"; });
}

void writeAnomaliesCsv(const std::filesystem::path& path, const std::vector<Anomaly>& anomalies) {
  drivers::writeFileAtomically(path.string(), [&](std::ostream& out) {
    out << "id,kind,x,y,z,min_x,min_y,min_z,max_x,max_y,max_z,area_m2,max_temperature_C,mean_temperature_C,"
           "surrounding_temperature_C,voxels,views,first_seen_s,last_seen_s\n"
        << std::setprecision(6) << std::fixed;
    for (const Anomaly& a : anomalies) {
      out << a.id << "," << a.kind;
      for (const Eigen::Vector3d* v : {&a.centroid, &a.boxMin, &a.boxMax}) out << "," << v->x() << "," << v->y() << "," << v->z();
      out << "," << a.areaM2 << "," << a.maxC << "," << a.meanC << ",";
      if (std::isfinite(a.surroundingC)) out << a.surroundingC;
      out << "," << a.voxels << "," << a.views << "," << a.firstSeenS << "," << a.lastSeenS << "\n";
    }
  });
}

std::vector<Anomaly> readAnomaliesJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::vector<Anomaly> out;
  try {
    const nlohmann::json doc = nlohmann::json::parse(in);
    for (const nlohmann::json& j : doc.at("anomalies")) {
      Anomaly a;
      a.id = j.at("id").get<int>();
      a.kind = j.at("kind").get<std::string>();
      a.centroid = vec(j.at("centroid"));
      a.boxMin = vec(j.at("bbox_min"));
      a.boxMax = vec(j.at("bbox_max"));
      a.areaM2 = j.at("area_m2").get<double>();
      a.voxels = j.at("voxels").get<int>();
      out.push_back(a);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not an anomalies file: " + e.what());
  }
  return out;
}

}  // namespace thermomap::host
