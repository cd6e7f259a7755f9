#include "sim/scene_embree.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "sim/primitive_surfaces.hpp"

namespace thermomap::drivers::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// What a triangle of an Embree triangle geometry stands for.
struct TriangleRef {
  int part;      // surface index within the primitive
  int triangle;  // the mesh's triangle, or -1 for a planar face
};

struct GeometryInfo {
  int primitive = -1;
  const Cylinder* cylinder = nullptr;  // user geometry
  const Mesh* mesh = nullptr;  // the scene's own (vector elements keep their address when it moves)
  std::vector<TriangleRef> triangles;
  std::vector<PlanarFace> faces;  // planar primitives: exact planes for the refinement
};

double planeHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  return n.dot(p - o) / n.dot(d);
}

Eigen::Vector3d toVec(float x, float y, float z) { return {x, y, z}; }

void cylinderBounds(const RTCBoundsFunctionArguments* args) {
  const Cylinder& c = *static_cast<const Cylinder*>(args->geometryUserPtr);
  Eigen::Vector3d lo, hi;
  boundsOf(c, lo, hi);
  RTCBounds* b = args->bounds_o;
  b->lower_x = static_cast<float>(lo.x()) - 1e-4f;
  b->lower_y = static_cast<float>(lo.y()) - 1e-4f;
  b->lower_z = static_cast<float>(lo.z()) - 1e-4f;
  b->upper_x = static_cast<float>(hi.x()) + 1e-4f;
  b->upper_y = static_cast<float>(hi.y()) + 1e-4f;
  b->upper_z = static_cast<float>(hi.z()) + 1e-4f;
}

// Embree calls these with N = 1 for single rays and N = 16 for the cameras' packets; every
// valid lane is a ray of its own.
void cylinderIntersect(const RTCIntersectFunctionNArguments* args) {
  const Cylinder& c = *static_cast<const Cylinder*>(args->geometryUserPtr);
  const unsigned N = args->N;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, N);
  for (unsigned i = 0; i < N; ++i) {
    if (!args->valid[i]) continue;
    const Eigen::Vector3d o = toVec(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
    const Eigen::Vector3d d = toVec(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
    const PrimitiveHit h = intersectCylinder(c, o, d, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i));
    if (h.t < 0) continue;
    RTCRayN_tfar(ray, N, i) = static_cast<float>(h.t);
    RTCHitN_u(hit, N, i) = static_cast<float>(h.part);
    RTCHitN_v(hit, N, i) = 0;
    RTCHitN_Ng_x(hit, N, i) = 0;
    RTCHitN_Ng_y(hit, N, i) = 0;
    RTCHitN_Ng_z(hit, N, i) = 1;
    RTCHitN_primID(hit, N, i) = args->primID;
    RTCHitN_geomID(hit, N, i) = args->geomID;
    RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
  }
}

void cylinderOccluded(const RTCOccludedFunctionNArguments* args) {
  const Cylinder& c = *static_cast<const Cylinder*>(args->geometryUserPtr);
  RTCRayN* r = args->ray;
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (!args->valid[i]) continue;
    const Eigen::Vector3d o = toVec(RTCRayN_org_x(r, N, i), RTCRayN_org_y(r, N, i), RTCRayN_org_z(r, N, i));
    const Eigen::Vector3d d = toVec(RTCRayN_dir_x(r, N, i), RTCRayN_dir_y(r, N, i), RTCRayN_dir_z(r, N, i));
    if (intersectCylinder(c, o, d, RTCRayN_tnear(r, N, i), RTCRayN_tfar(r, N, i)).t >= 0)
      RTCRayN_tfar(r, N, i) = -std::numeric_limits<float>::infinity();
  }
}

void initRay(RTCRay& ray, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tNear, double tMax) {
  ray.org_x = static_cast<float>(o.x());
  ray.org_y = static_cast<float>(o.y());
  ray.org_z = static_cast<float>(o.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = static_cast<float>(tNear);
  ray.tfar = static_cast<float>(std::min(tMax, 3e37));
  ray.time = 0;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
}

}  // namespace

struct EmbreeScene::Handles {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Cylinder> cylinders;  // user data: addresses fixed once reserved
  std::vector<GeometryInfo> geometries;  // by geomID

  ~Handles() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void addTriangles(int primitive, const std::vector<Eigen::Vector3d>& vertices,
                    const std::vector<std::array<int, 3>>& triangles, GeometryInfo info) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), vertices.size()));
    auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), triangles.size()));
    for (std::size_t i = 0; i < vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + static_cast<std::size_t>(k)] = static_cast<float>(vertices[i][k]);
    for (std::size_t i = 0; i < triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) ix[3 * i + static_cast<std::size_t>(k)] = static_cast<unsigned>(triangles[i][static_cast<std::size_t>(k)]);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    info.primitive = primitive;
    if (geometries.size() <= id) geometries.resize(id + 1);
    geometries[id] = std::move(info);
  }

  void addPlanar(int primitive, const Primitive& p) {
    GeometryInfo info;
    info.faces = planarFaces(p);
    std::vector<Eigen::Vector3d> vertices;
    std::vector<std::array<int, 3>> triangles;
    for (std::size_t f = 0; f < info.faces.size(); ++f) {
      const PlanarFace& face = info.faces[f];
      const int base = static_cast<int>(vertices.size());
      vertices.push_back(face.origin);
      vertices.push_back(face.origin + face.u);
      vertices.push_back(face.origin + face.v);
      triangles.push_back({base, base + 1, base + 2});
      info.triangles.push_back({static_cast<int>(f), -1});
      if (!face.triangle) {
        vertices.push_back(face.origin + face.u + face.v);
        triangles.push_back({base + 1, base + 3, base + 2});
        info.triangles.push_back({static_cast<int>(f), -1});
      }
    }
    addTriangles(primitive, vertices, triangles, std::move(info));
  }

  void addCylinder(int primitive, const Cylinder& c) {
    cylinders.push_back(c);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, 1);
    rtcSetGeometryUserData(g, &cylinders.back());
    rtcSetGeometryBoundsFunction(g, cylinderBounds, nullptr);
    rtcSetGeometryIntersectFunction(g, cylinderIntersect);
    rtcSetGeometryOccludedFunction(g, cylinderOccluded);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    if (geometries.size() <= id) geometries.resize(id + 1);
    geometries[id].primitive = primitive;
    geometries[id].cylinder = &cylinders.back();
  }
};

EmbreeScene::EmbreeScene(const std::vector<Primitive>& primitives) : handles_(std::make_unique<Handles>()) {
  Handles& h = *handles_;
  h.device = rtcNewDevice(nullptr);
  if (!h.device) throw std::runtime_error("Embree: cannot create a device (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  h.scene = rtcNewScene(h.device);
  rtcSetSceneFlags(h.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(h.scene, RTC_BUILD_QUALITY_HIGH);
  std::size_t cylinders = 0;
  for (const Primitive& p : primitives) cylinders += std::holds_alternative<Cylinder>(p) ? 1 : 0;
  h.cylinders.reserve(cylinders);
  for (std::size_t i = 0; i < primitives.size(); ++i) {
    const int index = static_cast<int>(i);
    const Primitive& p = primitives[i];
    if (const Cylinder* c = std::get_if<Cylinder>(&p)) {
      h.addCylinder(index, *c);
    } else if (const Mesh* m = std::get_if<Mesh>(&p)) {
      GeometryInfo info;
      info.mesh = m;
      for (std::size_t t = 0; t < m->triangles.size(); ++t) info.triangles.push_back({0, static_cast<int>(t)});
      h.addTriangles(index, m->vertices, m->triangles, std::move(info));
    } else {
      h.addPlanar(index, p);
    }
  }
  rtcCommitScene(h.scene);
  if (rtcGetDeviceError(h.device) != RTC_ERROR_NONE) throw std::runtime_error("Embree: building the scene failed");
}

EmbreeScene::~EmbreeScene() = default;

PrimitiveHit EmbreeScene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tNear,
                                    double tMax) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  initRay(rh.ray, origin, dir, tNear, tMax);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(handles_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
  return resolve(rh.hit.geomID, rh.hit.primID, rh.ray.tfar, origin, dir, tNear, tMax);
}

void EmbreeScene::intersect16(const Eigen::Vector3d& origin, const Eigen::Vector3d* dirs, int count, double tNear,
                              double tMax, PrimitiveHit* out) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int k = 0; k < 16; ++k) {
    valid[k] = k < count ? -1 : 0;
    const Eigen::Vector3d& d = dirs[k < count ? k : 0];
    rh.ray.org_x[k] = static_cast<float>(origin.x());
    rh.ray.org_y[k] = static_cast<float>(origin.y());
    rh.ray.org_z[k] = static_cast<float>(origin.z());
    rh.ray.dir_x[k] = static_cast<float>(d.x());
    rh.ray.dir_y[k] = static_cast<float>(d.y());
    rh.ray.dir_z[k] = static_cast<float>(d.z());
    rh.ray.tnear[k] = static_cast<float>(tNear);
    rh.ray.tfar[k] = static_cast<float>(std::min(tMax, 3e37));
    rh.ray.time[k] = 0;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = static_cast<unsigned>(k);
    rh.ray.flags[k] = 0;
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, handles_->scene, &context, &rh);
  for (int k = 0; k < count; ++k)
    out[k] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID
                 ? PrimitiveHit{}
                 : resolve(rh.hit.geomID[k], rh.hit.primID[k], rh.ray.tfar[k], origin, dirs[k], tNear, tMax);
}

PrimitiveHit EmbreeScene::resolve(unsigned geomID, unsigned primID, float tFar, const Eigen::Vector3d& origin,
                                  const Eigen::Vector3d& dir, double tNear, double tMax) const {
  const GeometryInfo& g = handles_->geometries[geomID];
  PrimitiveHit out;
  if (g.cylinder) {  // the same closed form, now on the double-precision ray
    out = intersectCylinder(*g.cylinder, origin, dir, tNear, tMax);
    if (out.t >= 0) {
      out.primitive = g.primitive;
      return out;
    }
    // A grazing hit that single precision found and double precision rejects: look again just
    // beyond it for the surface behind.
    const double beyond = static_cast<double>(tFar) * (1 + 1e-6) + 1e-6;
    return beyond < tMax ? intersect(origin, dir, beyond, tMax) : PrimitiveHit{};
  }
  const TriangleRef ref = g.triangles[primID];
  out.primitive = g.primitive;
  out.part = ref.part;
  out.triangle = ref.triangle;
  if (ref.triangle < 0) {
    const PlanarFace& f = g.faces[static_cast<std::size_t>(ref.part)];
    out.t = planeHit(origin, dir, f.origin, f.normal);
  } else {
    const Mesh& m = *g.mesh;
    const auto& tri = m.triangles[static_cast<std::size_t>(ref.triangle)];
    const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(tri[0])];
    const Eigen::Vector3d n = (m.vertices[static_cast<std::size_t>(tri[1])] - a).cross(m.vertices[static_cast<std::size_t>(tri[2])] - a);
    out.t = planeHit(origin, dir, a, n);
  }
  if (!std::isfinite(out.t)) out.t = static_cast<double>(tFar);  // a ray in the plane: keep Embree's
  return out;
}

bool EmbreeScene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tNear, double tMax) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  initRay(ray, origin, dir, tNear, tMax);
  rtcOccluded1(handles_->scene, &context, &ray);
  return ray.tfar < 0;
}

PrimitiveHit intersectCylinder(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tNear,
                               double tMax) {
  PrimitiveHit best;
  best.t = -1;
  const Eigen::Vector3d ab = c.b - c.a;
  const double length = ab.norm();
  const Eigen::Vector3d w = ab / length;
  const Eigen::Vector3d oa = o - c.a;
  const auto consider = [&](double t, int part) {
    if (t > tNear && t < tMax && (best.t < 0 || t < best.t)) {
      best.t = t;
      best.part = part;
    }
  };
  // Side: |oPerp + t dPerp|^2 = r^2, roots by the cancellation-free form.
  const Eigen::Vector3d dp = d - d.dot(w) * w, op = oa - oa.dot(w) * w;
  const double A = dp.squaredNorm(), B = op.dot(dp), C = op.squaredNorm() - c.radius * c.radius;
  const double disc = B * B - A * C;
  if (A > 0 && disc >= 0) {
    const double q = -(B + std::copysign(std::sqrt(disc), B));
    for (double t : {q / A, q != 0 ? C / q : q / A}) {
      const double s = (oa + t * d).dot(w);
      if (s >= 0 && s <= length) consider(t, 0);
    }
  }
  if (c.caps && d.dot(w) != 0)
    for (int end = 0; end < 2; ++end) {
      const Eigen::Vector3d centre = end == 0 ? c.a : c.b;
      const double t = (centre - o).dot(w) / d.dot(w);
      const Eigen::Vector3d r = o + t * d - centre;
      if ((r - r.dot(w) * w).squaredNorm() <= c.radius * c.radius) consider(t, 1 + end);
    }
  return best;
}

}  // namespace thermomap::drivers::sim
