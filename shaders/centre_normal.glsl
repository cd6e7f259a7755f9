// A map centroid's surface normal carried in its w component (gpu/voxel_map.hpp:
// encodeCentreNormal): w = 1 means no normal, w = 0 not computed (CentreNormals::Deferred: no
// camera saw the voxel); w = 2 + code, code = the octahedral coordinates of
// the unit normal in 10 bits each (an integer below 2^24, so w holds it exactly as a float).
#ifndef THERMOMAP_CENTRE_NORMAL_GLSL
#define THERMOMAP_CENTRE_NORMAL_GLSL

// The octahedron's lower half folded over its upper half (its own inverse).
vec2 octahedralFold(vec2 o) { return (1.0 - abs(o.yx)) * vec2(o.x >= 0.0 ? 1.0 : -1.0, o.y >= 0.0 ? 1.0 : -1.0); }

float encodeCentreNormal(vec3 n) {
  precise vec2 o = n.xy / ((abs(n.x) + abs(n.y)) + abs(n.z));
  if (n.z < 0.0) o = octahedralFold(o);
  precise vec2 scaled = (o * 0.5 + 0.5) * 1023.0 + 0.5;
  uvec2 q = min(uvec2(scaled), uvec2(1023u));
  return float(2u + (q.x | (q.y << 10)));
}

bool decodeCentreNormal(float w, out vec3 n) {
  n = vec3(0.0);
  if (!(w >= 2.0) || !(w < 16777216.0)) return false;
  uint code = uint(w) - 2u;
  precise vec2 o = vec2(float(code & 1023u), float((code >> 10) & 1023u)) * (2.0 / 1023.0) - 1.0;
  precise float z = (1.0 - abs(o.x)) - abs(o.y);
  precise vec2 xy = z < 0.0 ? octahedralFold(o) : o;
  n = vec3(xy, z);  // not normalised: callers divide by its length (no rounding of a normalize())
  return true;
}

#endif
