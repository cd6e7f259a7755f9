// The map's centroid pass (gpu::GpuVoxelMap::recordCentres), shared by its two kernels:
// voxel_centres scans the table for the voxels in the view cone and writes their centroids, or,
// with normals, lists their slots; voxel_centre_normals then gives each listed voxel its normal.
// (Two passes so that the normals, the costly part, run with every lane busy: in a scan of the
// table most lanes hold empty slots.) The output order depends on thread timing, the set does not.
// w = 1, or with withNormals the voxel's surface normal (centre_normal.glsl) from its 3x3x3
// neighbourhood: the eigenvector of the least eigenvalue of the neighbours' centroid covariance,
// where the neighbourhood is planar enough (the middle eigenvalue at least kPlanarity times the
// least) and holds at least 4 voxels.
// CPU reference: tests/reference/voxel_map.cpp (voxelCentres).
// Include after the definitions of slotKey() and slotGeometry().
#ifndef THERMOMAP_VOXEL_CENTRES_GLSL
#define THERMOMAP_VOXEL_CENTRES_GLSL
#include "centre_normal.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) buffer Out { vec4 centres[]; };  // read back by the deferred normals
// [0] centroids given an output place (some beyond maxOut), [1] left out (beyond maxOut, or not
// listed for want of room), [2] slots listed for the normals
layout(std430, binding = 1) buffer Count { uint outCount[]; };
layout(std430, binding = 2) buffer List { uint listed[]; };  // at most maxOut slots
layout(push_constant) uniform Push {
  uint capacity;
  uint maxOut;
  float voxelSize;
  float cosHalfAngle;  // keep centroids within this angle of the axis...
  vec4 apex;           // ...seen from apex.xyz, at most apex.w away (gpu::ViewCone)
  vec4 axis;
  uint onlyUnobserved;  // 1: only voxels without an RGB sample or without a temperature sample
  uint withNormals;  // GpuVoxelMap::CentreNormals: 0 w = 1; 1 w = the normal where there is one; 2 only voxels with
                     // one; 3 every voxel with w = 0 (Deferred: the normals later, by position)
  float invVoxelSize;  // as the accumulation kernel's voxel.y: a centroid falls in the voxel it maps it to
  uint pad;
} pc;

const float kPlanarity = 4.0;

// The centroid's offset in its voxel, in voxel edges.
vec3 offsetOf(uvec4 g) {
  precise vec3 o = (vec3(g.yzw) / float(g.x) + 0.5) / 1024.0;
  return o;
}

// The normal of the voxel at integer coordinates v with centroid offset o, if its neighbourhood
// is planar (see the top).
bool neighbourhoodNormal(ivec3 v, vec3 o, out vec3 n) {
  n = vec3(0.0);
  if (any(lessThan(v, ivec3(1 - kKeyBias))) || any(greaterThanEqual(v, ivec3(kKeyBias - 1)))) return false;
  // Offsets from the voxel's own centroid, in voxel edges (small numbers: no cancellation).
  precise vec3 sum = vec3(0.0);
  precise float xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
  uint count = 1u;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        uint s = findKey(packKey(v + ivec3(dx, dy, dz)), pc.capacity);
        if (s == kNoSlot) continue;
        uvec4 g = slotGeometry(s);
        if (g.x == 0u) continue;
        precise vec3 q = (vec3(dx, dy, dz) + offsetOf(g)) - o;
        sum += q;
        xx += q.x * q.x;
        xy += q.x * q.y;
        xz += q.x * q.z;
        yy += q.y * q.y;
        yz += q.y * q.z;
        zz += q.z * q.z;
        ++count;
      }
  if (count < 4u) return false;
  precise float inv = 1.0 / float(count);
  precise vec3 m = sum * inv;
  precise float a00 = xx * inv - m.x * m.x, a01 = xy * inv - m.x * m.y, a02 = xz * inv - m.x * m.z;
  precise float a11 = yy * inv - m.y * m.y, a12 = yz * inv - m.y * m.z, a22 = zz * inv - m.z * m.z;
  // Eigenvalues of the symmetric 3x3 matrix in closed form (trigonometric).
  precise float p1 = (a01 * a01 + a02 * a02) + a12 * a12;
  precise float q = ((a00 + a11) + a22) / 3.0;
  precise float b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  precise float p2 = ((b00 * b00 + b11 * b11) + b22 * b22) + 2.0 * p1;
  precise float p = sqrt(p2 / 6.0);
  if (!(p > 1e-6)) return false;  // isotropic: no plane
  precise float det = (b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02)) + a02 * (a01 * a12 - b11 * a02);
  precise float r = clamp(det / (2.0 * p * p * p), -1.0, 1.0);
  precise float phi = acos(r) / 3.0;
  precise float l1 = q + 2.0 * p * cos(phi);
  precise float l3 = q + 2.0 * p * cos(phi + 2.0943951);
  precise float l2 = (3.0 * q - l1) - l3;
  if (!(l2 >= kPlanarity * max(l3, 0.0)) || !(l2 > 1e-6)) return false;
  // The eigenvector of l3: the longest cross product of two rows of A - l3 I.
  precise vec3 r0 = vec3(a00 - l3, a01, a02), r1 = vec3(a01, a11 - l3, a12), r2 = vec3(a02, a12, a22 - l3);
  precise vec3 c01 = cross(r0, r1), c02 = cross(r0, r2), c12 = cross(r1, r2);
  precise float d01 = dot(c01, c01), d02 = dot(c02, c02), d12 = dot(c12, c12);
  precise vec3 best = d01 >= d02 && d01 >= d12 ? c01 : (d02 >= d12 ? c02 : c12);
  precise float len2 = max(max(d01, d02), d12);
  if (!(len2 > 0.0)) return false;
  n = best / sqrt(len2);
  return true;
}

// The centroid of the voxel with key k and geometry g, in metres.
vec3 centroidOf(uvec2 k, uvec4 g) {
  precise vec3 c = (vec3(unpackKey(k)) + offsetOf(g)) * pc.voxelSize;
  return c;
}

void emitCentre(vec3 c, float w) {
  uint i = atomicAdd(outCount[0], 1u);
  if (i < pc.maxOut) centres[i] = vec4(c, w);
  else atomicAdd(outCount[1], 1u);
}

#endif
