// Pinhole + OpenCV radial-tangential camera, mirrored on the host by gpu::GpuCamera.
// Every arithmetic step is `precise` and written in a fixed order, so the CPU reference
// (tests/reference/projection.cpp) reproduces the results bit for bit.
#ifndef THERMOMAP_CAMERA_GLSL
#define THERMOMAP_CAMERA_GLSL
#include "common.glsl"

struct GpuCamera {
  mat4 T_C_W;         // world -> camera, column-major
  vec4 focal_centre;  // fx fy cx cy
  vec4 radial;        // k1 k2 k3 max_normalised_radius^2
  vec4 tangential;    // p1 p2 near far
  uvec4 size;         // width height - -
};

const uint kProjected = 0u;
const uint kInvalidPoint = 1u;  // non-finite coordinates
const uint kBehind = 2u;        // z <= near (behind the camera or too close)
const uint kBeyond = 3u;        // z > far
const uint kOutside = 4u;       // outside the image or the valid field of view
const uint kNumProjectionOutcomes = 5u;

// Projects a world point. On kProjected, uv is the pixel position, depth the camera z and pixel
// the row-major index of the nearest pixel centre.
uint projectPoint(GpuCamera cam, vec3 p, out vec2 uv, out float depth, out uint pixel) {
  uv = vec2(kNaN);
  depth = kNaN;
  pixel = 0u;
  mat4 M = cam.T_C_W;
  precise float xc = ((M[0][0] * p.x + M[1][0] * p.y) + M[2][0] * p.z) + M[3][0];
  precise float yc = ((M[0][1] * p.x + M[1][1] * p.y) + M[2][1] * p.z) + M[3][1];
  precise float zc = ((M[0][2] * p.x + M[1][2] * p.y) + M[2][2] * p.z) + M[3][2];
  if (!isFiniteBits(xc) || !isFiniteBits(yc) || !isFiniteBits(zc)) return kInvalidPoint;
  if (zc <= cam.tangential.z) return kBehind;
  if (zc > cam.tangential.w) return kBeyond;

  precise float x = xc / zc;
  precise float y = yc / zc;
  precise float r2 = x * x + y * y;
  if (!(r2 <= cam.radial.w)) return kOutside;
  float k1 = cam.radial.x, k2 = cam.radial.y, k3 = cam.radial.z;
  float p1 = cam.tangential.x, p2 = cam.tangential.y;
  precise float radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  precise float xy2 = 2.0 * x * y;
  precise float xd = x * radial + p1 * xy2 + p2 * (r2 + 2.0 * x * x);
  precise float yd = y * radial + p1 * (r2 + 2.0 * y * y) + p2 * xy2;
  precise float u = cam.focal_centre.x * xd + cam.focal_centre.z;
  precise float v = cam.focal_centre.y * yd + cam.focal_centre.w;
  precise float fu = floor(u + 0.5);
  precise float fv = floor(v + 0.5);
  if (!(fu >= 0.0 && fv >= 0.0 && fu < float(cam.size.x) && fv < float(cam.size.y))) return kOutside;
  uv = vec2(u, v);
  depth = zc;
  pixel = uint(fv) * cam.size.x + uint(fu);
  return kProjected;
}

#endif
