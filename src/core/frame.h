#pragma once
// Orthonormal frame around a normal, templated on T (shading frames carry derivatives in naive AD).
#include "core/vec3.h"

namespace vg {

template <class T>
struct Frame {
  Vec3<T> s, t, n;

  Frame() = default;
  /// Builds a frame around unit normal n (Duff et al. 2017, branchless ONB).
  explicit Frame(const Vec3<T>& normal) : n(normal) {
    double sign = value(n.z) >= 0.0 ? 1.0 : -1.0;
    T a = T(-1.0) / (T(sign) + n.z);
    T b = n.x * n.y * a;
    s = Vec3<T>(T(1.0) + T(sign) * n.x * n.x * a, T(sign) * b, T(-sign) * n.x);
    t = Vec3<T>(b, T(sign) + n.y * n.y * a, -n.y);
  }
  Vec3<T> to_local(const Vec3<T>& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3<T> to_world(const Vec3<T>& v) const { return s * v.x + t * v.y + n * v.z; }
};

}  // namespace vg
