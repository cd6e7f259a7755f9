#include "host/anomalies.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <optional>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "host/georef_json.hpp"
#include "host/map_export.hpp"
#include "cold_lines.hpp"
#include "voxel_neighbourhood.hpp"

namespace thermomap::host {
namespace {

// Per point: hot, cold, or neither; plus the surroundings' temperature.
struct Classified {
  std::vector<char> hot, cold;
  std::vector<double> surrounding;  // median of the surroundings; NaN: too little context
};

// A surface class: the normal's dominant axis and the position along it in steps of
// kPlaneStep, so a wall is compared with the wall, not with the sunlit floor in front of it nor
// with the far face of a pillar. Edges and corners (neighbours disagree on the normal) and points
// without a normal compare with everything around them.
constexpr double kPlaneStep = 0.25;  // m
constexpr int kAnySurface = std::numeric_limits<int>::min();

int surfaceClassOf(const MapPoint& p, const LocalSurface& s, const AnomalyConfig& c) {
  if (!s.planar(1.0f / 3.0f, c.coldMinCoherence)) return kAnySurface;
  const glm::vec3 a = glm::abs(s.normal);
  const int axis = a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2;
  return axis + 3 * int(std::floor(double(p.position[axis]) / kPlaneStep));
}

struct Background {
  double low = 0, median = 0, high = 0;  // quartiles of the surroundings' temperatures
};

Classified classify(const std::vector<MapPoint>& points, const std::vector<LocalSurface>& surfaces, const AnomalyConfig& c) {
  Classified out{std::vector<char>(points.size(), 0), std::vector<char>(points.size(), 0),
                 std::vector<double>(points.size(), std::numeric_limits<double>::quiet_NaN())};
  // The surroundings of a point: the observed points of its surface class in the box of 3
  // cells of coldRadius around its cell. Hot means above their upper quartile, cold below their
  // lower quartile: at a sun-shade edge both plateaus and the blurred band between them lie
  // within the quartiles as long as each side holds a quarter of the box, while a compact
  // anomaly (under a quarter of the box) leaves them on the surface's own temperature.
  const double cell = c.coldRadius;
  std::unordered_map<glm::ivec4, std::vector<float>, CellHash> members;  // (cell, surface class) -> temperatures
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!observed(points[i], c)) continue;
    const glm::ivec3 k = cellOf(points[i].position, cell);
    const int o = surfaceClassOf(points[i], surfaces[i], c);
    members[glm::ivec4(k, o)].push_back(points[i].temperature);
    if (o != kAnySurface) members[glm::ivec4(k, kAnySurface)].push_back(points[i].temperature);
  }
  std::unordered_map<glm::ivec4, std::optional<Background>, CellHash> background;  // none: too little context
  for (const auto& [key, unused] : members) {
    std::vector<float> around;
    // The same plane within a step either side (a wall's voxels scatter by the range noise).
    const std::vector<int> planes = key.w == kAnySurface ? std::vector<int>{0} : std::vector<int>{-3, 0, 3};
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          for (int dw : planes) {
            const auto it = members.find(key + glm::ivec4(dx, dy, dz, dw));
            if (it != members.end()) around.insert(around.end(), it->second.begin(), it->second.end());
          }
    std::optional<Background>& b = background[key];
    if (around.size() < 27) continue;
    b = Background{quantile(around, 0.25), quantile(around, 0.5), quantile(around, 0.75)};
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    if (!observed(p, c)) continue;
    const std::optional<Background>& b = background.at(glm::ivec4(cellOf(p.position, cell), surfaceClassOf(p, surfaces[i], c)));
    if (!b) continue;
    out.surrounding[i] = b->median;
    // A frame's threshold follows its warmest pixels (sunlit paving), which can hide a hot pipe
    // on a shaded wall; the 3D contrast alone decides when it is strong.
    out.hot[i] = (double(p.hotProbability) >= c.hotProbability && double(p.temperature) >= b->high + c.hotDeltaK) ||
                 double(p.temperature) >= b->high + std::max(c.hotStrongDeltaK, c.hotDeltaK);
    // Cold only inside a plain surface: at edges and corners a voxel mixes faces in sun and
    // shade, and on a surface's rim its thermal pixels mix with what lies behind.
    out.cold[i] = !out.hot[i] && double(p.temperature) <= b->low - c.coldDeltaK &&
                  surfaces[i].planar(c.coldMaxCurvature, c.coldMinCoherence) && !surfaces[i].nearRim;
  }
  return out;
}

// Connected components over the points flagged in `flag`, linking voxels up to `reach` cells
// apart (1: 26-connectivity), as lists of point indices.
std::vector<std::vector<std::size_t>> clusters(const std::vector<MapPoint>& points, double voxelSize, const std::vector<char>& flag,
                                               int reach) {
  std::unordered_map<glm::ivec3, std::size_t, CellHash> index;
  std::vector<glm::ivec3> cells(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    cells[i] = cellOf(points[i].position, voxelSize);
    if (flag[i]) index[cells[i]] = i;
  }
  std::vector<std::vector<std::size_t>> out;
  std::vector<char> seen(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!flag[i] || seen[i]) continue;
    std::vector<std::size_t> members{i};
    seen[i] = 1;
    for (std::size_t head = 0; head < members.size(); ++head) {
      const glm::ivec3 k = cells[members[head]];
      for (int dz = -reach; dz <= reach; ++dz)
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dx = -reach; dx <= reach; ++dx) {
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

constexpr double kSamePlaneCos = 0.87;  // a hot cluster's ring: normals within 30 deg of its own

// The cluster's own ring (AnomalyConfig::ringM): does it stand out against it? Without enough
// ring (fewer than 20 observed voxels) the cluster keeps the benefit of the doubt.
bool standsOutOfItsRing(const std::vector<MapPoint>& points, const std::vector<LocalSurface>& surfaces,
                        const PointCells& cells, std::vector<std::size_t> members, bool hot,
                        const std::vector<char>& hotVoxels, const AnomalyConfig& c) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  for (std::size_t i : members) {
    centroid += position(points[i]);
    const glm::vec3 n = surfaces[i].normal;
    // Normals of one plane may point either way: align them with the first.
    const Eigen::Vector3d ni(n.x, n.y, n.z);
    normal += normal.dot(ni) < 0 ? -ni : ni;
  }
  centroid /= double(members.size());
  if (normal.norm() == 0) return true;
  normal.normalize();
  double radius = 0;
  for (std::size_t i : members)
    radius = std::max(radius, (position(points[i]) - centroid).norm());
  const double reach = radius + c.ringM;
  std::sort(members.begin(), members.end());
  // ringL: the luminance of the ring's thermally observed voxels; unseenL: of those the thermal
  // camera did not observe.
  std::vector<double> ringT, ringL, ownL, unseenL;
  cells.near(centroid, reach, [&](std::size_t i) {
    const MapPoint& p = points[i];
    const Eigen::Vector3d d = position(p) - centroid;
    if (d.squaredNorm() > reach * reach || std::abs(d.dot(normal)) > 0.15) return;
    if (std::binary_search(members.begin(), members.end(), i)) {
      if (p.coloured()) ownL.push_back(luminance(p));
      return;
    }
    // A hot cluster's ring is its own plane: not the sunlit ground at the foot of a wall, inside
    // the slab but across it. (A cold one keeps the whole slab: a shadow on the ground is judged
    // against the shade around it, pillar feet included.)
    const glm::vec3 n = surfaces[i].normal;
    if (hot && std::abs(normal.dot(Eigen::Vector3d(n.x, n.y, n.z))) < kSamePlaneCos) return;
    if (!observed(p, c)) {
      if (p.coloured()) unseenL.push_back(luminance(p));
      return;
    }
    // Hot voxels are not a hot cluster's surroundings: fragments below min_voxels, the faces of
    // the same object that a gap splits off. (Cold ones stay: a shadow's ring is mostly more
    // shadow, which is what rejects it.)
    if (hot && hotVoxels[i]) return;
    ringT.push_back(p.temperature);
    if (p.coloured()) ringL.push_back(luminance(p));
  });
  if (ringT.size() < 20) return true;
  double meanT = 0;
  for (std::size_t i : members) meanT += double(points[i].temperature);
  meanT /= double(members.size());
  // Beyond the ring's quartiles, as the voxels beyond their surroundings': a strip of sunlit
  // ground along a shadow's edge has as much sun as shade in its ring, and is no anomaly.
  if (hot ? meanT < quantile(ringT, 0.75) + c.hotRingDeltaK : meanT > quantile(ringT, 0.25) - c.coldRingDeltaK)
    return false;
  const double maxRatio = hot ? c.hotMaxLuminanceRatio : c.coldMaxLuminanceRatio;
  if (maxRatio <= 0 || ownL.size() < members.size() / 2 || ringL.size() < 20) return true;
  const double own = quantile(ownL, 0.5), ring = quantile(ringL, 0.5);
  if (!(ring > 0)) return true;
  // In RGB against the same ring. Cold: no brighter than it (see AnomalyConfig).
  if (!hot) return own <= maxRatio * ring;
  // Hot: far brighter than the ring the thermal camera saw, and lit like the larger part of the
  // ring it did not see (solar loading: sunlit ground at the edge of the thermal view, the part
  // of its ring in view in shade, the sunlit rest outside it). A sunlit pipe or box on a shaded
  // wall is brighter than a ring seen mostly in thermal (its own unseen faces are few).
  constexpr double kLitAlike = 1.25;  // luminance ratio within which two surfaces count as lit alike
  const bool litLikeTheUnseen = unseenL.size() >= std::max<std::size_t>(20, ringL.size()) &&
                                own <= kLitAlike * quantile(unseenL, 0.5);
  return !(own > maxRatio * ring && litLikeTheUnseen);
}

}  // namespace

std::vector<Anomaly> findAnomalies(const std::vector<gpu::VoxelRecord>& voxels, double voxelSize, const AnomalyConfig& c) {
  const std::vector<MapPoint> points = compactMap(voxels, voxelSize);
  return findAnomalies(points, localSurfaces(points, voxelSize), voxelSize, c);
}

std::vector<Anomaly> findAnomalies(const std::vector<MapPoint>& points, const std::vector<LocalSurface>& surfaces,
                                   double voxelSize, const AnomalyConfig& c, std::vector<int>* anomalyOf) {
  if (surfaces.size() != points.size())
    throw InputError("anomalies: " + std::to_string(surfaces.size()) + " surfaces for " + std::to_string(points.size()) + " points");
  const Classified k = classify(points, surfaces, c);
  const PointCells cells(points, c.ringM);
  std::vector<Anomaly> out;
  std::vector<std::vector<std::size_t>> memberLists;  // parallel to out
  const auto add = [&](const std::vector<std::size_t>& members, const char* kind, const char* shape) {
    const bool hot = std::string(kind) == "hot";
    Anomaly a;
    a.kind = kind;
    a.shape = shape;
    a.voxels = int(members.size());
    a.boxMin = Eigen::Vector3d::Constant(1e300);
    a.boxMax = Eigen::Vector3d::Constant(-1e300);
    a.maxC = hot ? -1e300 : 1e300;
    double sumT = 0, sumSurround = 0;
    std::uint32_t first = ~0u, last = 0;
    for (std::size_t i : members) {
      const MapPoint& v = points[i];
      const Eigen::Vector3d p = position(v);
      a.centroid += p;
      a.boxMin = a.boxMin.cwiseMin(p);
      a.boxMax = a.boxMax.cwiseMax(p);
      const double t = v.temperature;
      sumT += t;
      sumSurround += k.surrounding[i];
      a.maxC = hot ? std::max(a.maxC, double(v.temperatureMax)) : std::min(a.maxC, t);
      a.views = std::max(a.views, int(v.thermalSamples));
      // Normals are signless: each counts in the sense of the first.
      const Eigen::Vector3d n(surfaces[i].normal.x, surfaces[i].normal.y, surfaces[i].normal.z);
      a.normal += a.normal.dot(n) < 0 ? -n : n;
      first = std::min(first, v.firstMs);
      last = std::max(last, v.lastMs);
    }
    const double n = double(members.size());
    a.centroid /= n;
    if (a.normal.norm() > 1e-9) a.normal.normalize();
    a.meanC = sumT / n;
    a.surroundingC = sumSurround / n;
    a.areaM2 = n * voxelSize * voxelSize;
    a.firstSeenS = first == ~0u ? 0 : first * 1e-3;
    a.lastSeenS = last * 1e-3;
    out.push_back(a);
    memberLists.push_back(members);
  };
  // Touching voxels first, dropping clusters below minVoxels; then the fragments of one region
  // (split by a voxel or two that missed a threshold) join into one anomaly.
  const int reach = 1 + int(std::floor(c.mergeGap / voxelSize + 1e-9));
  const auto merged = [&](const std::vector<char>& flag) {
    std::vector<char> kept(points.size(), 0);
    for (const std::vector<std::size_t>& members : clusters(points, voxelSize, flag, 1))
      if (int(members.size()) >= c.minVoxels)
        for (std::size_t i : members) kept[i] = 1;
    return clusters(points, voxelSize, kept, reach);
  };
  for (const char* kind : {"hot", "cold"}) {
    const bool hot = std::string(kind) == "hot";
    for (const std::vector<std::size_t>& members : merged(hot ? k.hot : k.cold))
      if (standsOutOfItsRing(points, surfaces, cells, members, hot, k.hot, c)) add(members, kind, "region");
  }
  // Cold lines among the rest; one that touches a cold region (within the merge gap) is part of
  // it, already reported.
  std::vector<char> taken(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) taken[i] = k.hot[i] || k.cold[i];
  std::unordered_map<glm::ivec3, char, CellHash> coldRegion;
  for (std::size_t a = 0; a < out.size(); ++a)
    if (out[a].kind == "cold")
      for (std::size_t i : memberLists[a]) coldRegion[cellOf(points[i].position, voxelSize)] = 1;
  const auto touchesColdRegion = [&](const std::vector<std::size_t>& members) {
    for (std::size_t i : members) {
      const glm::ivec3 cell = cellOf(points[i].position, voxelSize);
      for (int dz = -reach; dz <= reach; ++dz)
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dx = -reach; dx <= reach; ++dx)
            if (coldRegion.count(cell + glm::ivec3(dx, dy, dz))) return true;
    }
    return false;
  };
  for (const std::vector<std::size_t>& members : merged(coldLineVoxels(points, surfaces, voxelSize, c, k.surrounding, taken)))
    if (isLine(points, members, c) && !touchesColdRegion(members)) add(members, "cold", "line");
  // Largest first within each kind; ids from 1.
  std::vector<std::size_t> order(out.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return out[a].kind != out[b].kind ? out[a].kind == "hot" : out[a].voxels > out[b].voxels;
  });
  std::vector<Anomaly> sorted;
  if (anomalyOf) anomalyOf->assign(points.size(), 0);
  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    sorted.push_back(out[order[rank]]);
    sorted.back().id = int(rank + 1);
    if (anomalyOf)
      for (std::size_t i : memberLists[order[rank]]) (*anomalyOf)[i] = int(rank + 1);
  }
  out = std::move(sorted);
  return out;
}

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d vec(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

void writeAnomaliesJson(const std::filesystem::path& path, const std::vector<Anomaly>& anomalies,
                        const Georeference* georef) {
  nlohmann::json list = nlohmann::json::array();
  for (const Anomaly& a : anomalies) {
    list.push_back({{"id", a.id}, {"kind", a.kind}, {"shape", a.shape}, {"centroid", vec(a.centroid)}, {"bbox_min", vec(a.boxMin)},
                    {"bbox_max", vec(a.boxMax)}, {"area_m2", a.areaM2}, {"max_temperature_C", number(a.maxC)},
                    {"mean_temperature_C", number(a.meanC)}, {"surrounding_temperature_C", number(a.surroundingC)},
                    {"voxels", a.voxels}, {"views", a.views}, {"first_seen_s", a.firstSeenS},
                    {"last_seen_s", a.lastSeenS}, {"normal", vec(a.normal)}});
    if (a.bestView)
      list.back()["best_view"] = nlohmann::json{{"frame", a.bestView->frame}, {"time_s", a.bestView->timeS},
                                                {"eye", vec(a.bestView->eye)},
                                                {"orientation_wxyz", {a.bestView->orientation.w(), a.bestView->orientation.x(),
                                                                      a.bestView->orientation.y(), a.bestView->orientation.z()}},
                                                {"distance_m", a.bestView->distanceM},
                                                {"incidence_deg", number(a.bestView->incidenceDeg)},
                                                {"spot_temperature_C", number(a.bestView->spotC)}};
  }
  nlohmann::json doc = {{"frame", "W"}, {"anomalies", list}};
  if (georef) {
    doc["crs"] = georef->crs;
    doc["crs_name"] = georef->crsName;
    const std::vector<nlohmann::json> positions = anomalyCrsPositions(*georef, anomalies);
    for (std::size_t i = 0; i < positions.size(); ++i) doc["anomalies"][i].update(positions[i]);
  }
  writeFileAtomically(path.string(), [&](std::ostream& out) { out << doc.dump(2) << "\n"; });
}

void writeAnomaliesCsv(const std::filesystem::path& path, const std::vector<Anomaly>& anomalies) {
  writeFileAtomically(path.string(), [&](std::ostream& out) {
    out << "id,kind,x,y,z,min_x,min_y,min_z,max_x,max_y,max_z,area_m2,max_temperature_C,mean_temperature_C,"
           "surrounding_temperature_C,voxels,views,first_seen_s,last_seen_s,shape\n"
        << std::setprecision(6) << std::fixed;
    for (const Anomaly& a : anomalies) {
      out << a.id << "," << a.kind;
      for (const Eigen::Vector3d* v : {&a.centroid, &a.boxMin, &a.boxMax}) out << "," << v->x() << "," << v->y() << "," << v->z();
      out << "," << a.areaM2 << "," << a.maxC << "," << a.meanC << ",";
      if (std::isfinite(a.surroundingC)) out << a.surroundingC;
      out << "," << a.voxels << "," << a.views << "," << a.firstSeenS << "," << a.lastSeenS << "," << a.shape << "\n";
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
      a.shape = j.value("shape", std::string("region"));  // files from before lines were found
      a.centroid = vec(j.at("centroid"));
      a.boxMin = vec(j.at("bbox_min"));
      a.boxMax = vec(j.at("bbox_max"));
      a.areaM2 = j.at("area_m2").get<double>();
      a.voxels = j.at("voxels").get<int>();
      const auto temperature = [&](const char* key) {
        return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
      };
      a.maxC = temperature("max_temperature_C");
      a.meanC = temperature("mean_temperature_C");
      a.surroundingC = temperature("surrounding_temperature_C");
      a.views = j.value("views", 0);
      a.firstSeenS = j.value("first_seen_s", 0.0);
      a.lastSeenS = j.value("last_seen_s", 0.0);
      if (j.contains("normal")) a.normal = vec(j.at("normal"));  // files from before normals were kept
      if (j.contains("best_view")) {
        const nlohmann::json& v = j["best_view"];
        AnomalyView view;
        view.frame = v.at("frame").get<std::uint64_t>();
        view.timeS = v.at("time_s").get<double>();
        view.eye = vec(v.at("eye"));
        if (v.contains("orientation_wxyz")) {
          const nlohmann::json& q = v["orientation_wxyz"];
          view.orientation = Eigen::Quaterniond(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(),
                                                q.at(3).get<double>());
        }
        view.distanceM = v.at("distance_m").get<double>();
        view.incidenceDeg = v["incidence_deg"].is_number() ? v["incidence_deg"].get<double>() : std::nan("");
        view.spotC = v["spot_temperature_C"].is_number() ? v["spot_temperature_C"].get<double>() : std::nan("");
        a.bestView = view;
      }
      out.push_back(a);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not an anomalies file: " + e.what());
  }
  return out;
}

void transformAnomalies(const Eigen::Isometry3d& T, std::vector<Anomaly>& anomalies) {
  for (Anomaly& a : anomalies) {
    a.centroid = T * a.centroid;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d c((corner & 1 ? a.boxMax : a.boxMin).x(), (corner & 2 ? a.boxMax : a.boxMin).y(),
                              (corner & 4 ? a.boxMax : a.boxMin).z());
      lo = lo.cwiseMin(T * c);
      hi = hi.cwiseMax(T * c);
    }
    a.boxMin = lo;
    a.boxMax = hi;
    a.normal = T.linear() * a.normal;
    if (a.bestView) {
      a.bestView->eye = T * a.bestView->eye;
      a.bestView->orientation = Eigen::Quaterniond(T.linear() * a.bestView->orientation.toRotationMatrix());
    }
  }
}

void orientNormals(std::vector<Anomaly>& anomalies, const std::vector<Eigen::Vector3d>& viewpoints) {
  for (Anomaly& a : anomalies) {
    const Eigen::Vector3d* nearest = nullptr;
    for (const Eigen::Vector3d& v : viewpoints)
      if (!nearest || (v - a.centroid).squaredNorm() < (*nearest - a.centroid).squaredNorm()) nearest = &v;
    if (nearest && a.normal.dot(*nearest - a.centroid) < 0) a.normal = -a.normal;
  }
}

}  // namespace thermomap::host
