#include "estimators/reparam/emitter_kernel.h"

#include <algorithm>

namespace vg {

std::optional<EmitterPlane> emitter_rectangle(const Scene& scene, const Emitter& e,
                                              const std::vector<Vec3d>& P) {
  if (!e.is_area()) return std::nullopt;
  return EmitterPlane::of(scene.meshes[e.mesh], P);
}

const Emitter* first_emitter_not_a_rectangle(const Scene& scene) {
  for (const Emitter& e : scene.emitters)
    if (!emitter_rectangle(scene, e, scene.meshes[e.mesh].positions)) return &e;
  return nullptr;
}

std::optional<EmitterPlane> EmitterPlane::of(const Mesh& m, const std::vector<Vec3d>& P) {
  if (m.uvs.empty() || m.triangles.empty()) return std::nullopt;
  std::optional<EmitterPlane> plane;
  double triangles_area = 0, umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
  for (const auto& tri : m.triangles) {
    const Vec3d &p0 = P[tri[0]], &p1 = P[tri[1]], &p2 = P[tri[2]];
    const Vec2d &t0 = m.uvs[tri[0]], &t1 = m.uvs[tri[1]], &t2 = m.uvs[tri[2]];
    // [p1 − p0, p2 − p0] = [du, dv] · [t1 − t0, t2 − t0]: invert the 2×2 uv matrix.
    const double a = t1.x - t0.x, b = t2.x - t0.x, c = t1.y - t0.y, d = t2.y - t0.y, det = a * d - b * c;
    if (!(std::abs(det) > 1e-12)) return std::nullopt;
    const Vec3d e1 = p1 - p0, e2 = p2 - p0;
    EmitterPlane here;
    here.du = (e1 * d - e2 * c) / det;
    here.dv = (e2 * a - e1 * b) / det;
    here.origin = p0 - here.du * t0.x - here.dv * t0.y;
    const Vec3d n = cross(e1, e2);
    here.area = length(cross(here.du, here.dv));
    if (!(here.area > 0)) return std::nullopt;
    here.normal = n / length(n);
    triangles_area += 0.5 * length(n);
    if (!plane) {
      plane = here;
    } else {
      // One affine map for every triangle, one front side.
      const double scale = std::max(length(plane->du), length(plane->dv));
      if (length(here.du - plane->du) > 1e-9 * scale || length(here.dv - plane->dv) > 1e-9 * scale ||
          length(here.origin - plane->origin) > 1e-9 * scale || dot(here.normal, plane->normal) < 1 - 1e-9)
        return std::nullopt;
    }
    for (const Vec2d& t : {t0, t1, t2})
      umin = std::min(umin, t.x), umax = std::max(umax, t.x), vmin = std::min(vmin, t.y),
      vmax = std::max(vmax, t.y);
  }
  // The triangles tile exactly the unit square of uv.
  const double tol = 1e-9;
  if (std::abs(umin) > tol || std::abs(vmin) > tol || std::abs(umax - 1) > tol || std::abs(vmax - 1) > tol ||
      std::abs(triangles_area - plane->area) > 1e-6 * plane->area)
    return std::nullopt;
  return plane;
}

}  // namespace vg
