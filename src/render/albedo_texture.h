#pragma once
// A diffuse material's albedo at a surface point: its uniform albedo, or its texture (scene.h AlbedoTexture)
// looked up bilinearly at the hit's uv. Bilinear between texel centres keeps the albedo continuous in uv, so
// a texel parameter moves no discontinuity, and the uv of a moving hit carries its own derivative through
// the interpolation weights.
#include <algorithm>
#include <cmath>

#include "scene/scene_state.h"

namespace vg {

template <class T>
Vec3<T> albedo_at(const MaterialState<T>& m, const T& u, const T& v) {
  if (m.texels.empty()) return m.albedo;
  // Texel (i, j) has its centre at ((i + ½) / nx, (j + ½) / ny); outside the outer centres the border texel
  // holds (the weight of the clamped neighbour is taken from the same texel).
  const T x = u * double(m.texture_nx) - 0.5, y = v * double(m.texture_ny) - 0.5;
  const double x0 = std::floor(value(x)), y0 = std::floor(value(y));
  const T fx = x - x0, fy = y - y0;
  auto clamp_index = [](double i, int n) { return std::clamp(int(i), 0, n - 1); };
  const int i0 = clamp_index(x0, m.texture_nx), i1 = clamp_index(x0 + 1, m.texture_nx);
  const int j0 = clamp_index(y0, m.texture_ny), j1 = clamp_index(y0 + 1, m.texture_ny);
  auto at = [&](int i, int j) -> const Vec3<T>& { return m.texels[size_t(j) * m.texture_nx + i]; };
  const Vec3<T> bottom = at(i0, j0) * (T(1.0) - fx) + at(i1, j0) * fx;
  const Vec3<T> top = at(i0, j1) * (T(1.0) - fx) + at(i1, j1) * fx;
  return bottom * (T(1.0) - fy) + top * fy;
}

}  // namespace vg
