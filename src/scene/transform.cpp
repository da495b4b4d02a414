#include "scene/transform.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace vg {

// Rotation by Euler angles in degrees, applied about x, then y, then z. Angles are reduced to (−360, 360)
// first (exactly: fmod is), so that an angle of any finite size is a rotation, not ∞ radians and NaN.
Vec3d rotate_euler(const Vec3d& v, const Vec3d& deg) {
  Vec3d r = v;
  for (int axis = 0; axis < 3; ++axis) {
    double a = deg_to_rad(std::fmod(deg[axis], 360.0)), c = std::cos(a), s = std::sin(a);
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    double ri = c * r[i] - s * r[j], rj = s * r[i] + c * r[j];
    r[i] = ri, r[j] = rj;
  }
  return r;
}

// A normal under the scale (the inverse transpose: n / scale), of unit length. A very large or small scale
// can take |n / scale|² out of double's range, so such a vector is divided by its largest component first.
Vec3d scaled_normal(const Vec3d& n, const Vec3d& scale) {
  Vec3d v = n / scale;
  const double largest = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (!(largest > 1e-100 && largest < 1e100)) v = v / largest;
  return normalize(v);
}

Mesh to_world(const ShapeData& s, const Transform& t) {
  Mesh m;
  for (const auto& p : s.positions) m.positions.push_back(rotate_euler(p * t.scale, t.rotate) + t.translate);
  for (const auto& n : s.normals) m.normals.push_back(rotate_euler(scaled_normal(n, t.scale), t.rotate));
  m.uvs = s.uvs;
  m.triangles = s.triangles;
  // A mirroring scale flips the winding: restore outward-facing geometric normals.
  if (t.scale.x * t.scale.y * t.scale.z < 0)
    for (auto& tri : m.triangles) std::swap(tri[1], tri[2]);
  Vec3d lo(1e300), hi(-1e300);
  for (const auto& p : m.positions)
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
  m.centre = (lo + hi) * 0.5;
  return m;
}

}  // namespace vg
