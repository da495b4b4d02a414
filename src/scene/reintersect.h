#pragma once
// Differentiable re-intersection: the triangle Embree found is intersected again in the scalar type T from
// the (parameter-dependent) vertices of SceneState<T>, so that the hit's distance, position, normals and uv
// carry derivatives (paper §6; docs/design.md § The scalar type).
#include "scene/scene_state.h"

namespace vg {

template <class T>
struct SurfaceHit {
  int mesh = -1, triangle = -1;
  T t{0.0};            ///< distance along the (unit or not) ray direction
  T b1{0.0}, b2{0.0};  ///< barycentrics of vertices 1 and 2
  Vec3<T> p;           ///< position
  Vec3<T> ng;          ///< unit geometric normal, oriented by the triangle's winding
  Vec3<T> ns;          ///< unit shading normal (interpolated vertex normals, or ng)
  T u{0.0}, v{0.0};    ///< texture coordinates (mesh uv, or barycentrics)
  T area{0.0};         ///< area of the hit triangle
};

/// A hit found in double as a hit in T, without derivatives (for a hit that nothing moves).
template <class T>
SurfaceHit<T> lift_hit(const SurfaceHit<double>& h) {
  SurfaceHit<T> o;
  o.mesh = h.mesh, o.triangle = h.triangle;
  o.t = T(h.t), o.b1 = T(h.b1), o.b2 = T(h.b2);
  o.p = Vec3<T>(h.p), o.ng = Vec3<T>(h.ng), o.ns = Vec3<T>(h.ns);
  o.u = T(h.u), o.v = T(h.v), o.area = T(h.area);
  return o;
}

/// Position at barycentrics (b1, b2): a point attached to the (moving) surface.
template <class T>
Vec3<T> surface_position(const Scene& scene, const SceneState<T>& state, int mesh, int tri, double b1,
                         double b2) {
  const auto& idx = scene.meshes[mesh].triangles[tri];
  const auto& P = state.positions[mesh];
  return P[idx[0]] * T(1.0 - b1 - b2) + P[idx[1]] * T(b1) + P[idx[2]] * T(b2);
}

/// The same and the unit geometric normal there.
template <class T>
void surface_position(const Scene& scene, const SceneState<T>& state, int mesh, int tri, double b1, double b2,
                      Vec3<T>& p, Vec3<T>& ng) {
  const auto& idx = scene.meshes[mesh].triangles[tri];
  const auto& P = state.positions[mesh];
  p = surface_position(scene, state, mesh, tri, b1, b2);
  ng = normalize(cross(P[idx[1]] - P[idx[0]], P[idx[2]] - P[idx[0]]));
}

/// Fills everything but t and p from barycentrics (b1, b2) on the given triangle.
template <class T>
SurfaceHit<T> surface_attributes(const Scene& scene, const SceneState<T>& state, int mesh, int tri,
                                 const T& b1, const T& b2, const T& b0) {
  const Mesh& m = scene.meshes[mesh];
  const auto& idx = m.triangles[tri];
  const auto& P = state.positions[mesh];
  const Vec3<T>&p0 = P[idx[0]], &p1 = P[idx[1]], &p2 = P[idx[2]];
  SurfaceHit<T> h;
  h.mesh = mesh, h.triangle = tri, h.b1 = b1, h.b2 = b2;
  Vec3<T> c = cross(p1 - p0, p2 - p0);
  T len = length(c);
  h.area = len * T(0.5);
  h.ng = c / len;
  if (!m.normals.empty()) {
    const auto& N = state.normals[mesh];
    h.ns = normalize(N[idx[0]] * b0 + N[idx[1]] * b1 + N[idx[2]] * b2);
  } else {
    h.ns = h.ng;
  }
  if (!m.uvs.empty()) {
    const Vec2d &t0 = m.uvs[idx[0]], &t1 = m.uvs[idx[1]], &t2 = m.uvs[idx[2]];
    h.u = b0 * T(t0.x) + b1 * T(t1.x) + b2 * T(t2.x);
    h.v = b0 * T(t0.y) + b1 * T(t1.y) + b2 * T(t2.y);
  } else {
    h.u = b1, h.v = b2;
  }
  return h;
}

/// Fills everything but t from barycentrics (b1, b2) on the given triangle.
template <class T>
SurfaceHit<T> surface_point(const Scene& scene, const SceneState<T>& state, int mesh, int tri, const T& b1,
                            const T& b2) {
  const T b0 = T(1.0) - b1 - b2;
  SurfaceHit<T> h = surface_attributes(scene, state, mesh, tri, b1, b2, b0);
  const auto& idx = scene.meshes[mesh].triangles[tri];
  const auto& P = state.positions[mesh];
  h.p = P[idx[0]] * b0 + P[idx[1]] * b1 + P[idx[2]] * b2;
  return h;
}

/// Möller–Trumbore intersection of the ray o + t d with the given triangle, in T. The position is o + t d,
/// so it slides with the moving triangle along the fixed ray (the "attached" hit of naive AD).
template <class T>
SurfaceHit<T> reintersect(const Scene& scene, const SceneState<T>& state, int mesh, int tri, const Vec3<T>& o,
                          const Vec3<T>& d) {
  const auto& idx = scene.meshes[mesh].triangles[tri];
  const auto& P = state.positions[mesh];
  const Vec3<T>&p0 = P[idx[0]], &p1 = P[idx[1]], &p2 = P[idx[2]];
  const Vec3<T> e1 = p1 - p0, e2 = p2 - p0;
  const Vec3<T> pvec = cross(d, e2);
  const T inv_det = T(1.0) / dot(e1, pvec);
  const Vec3<T> tvec = o - p0;
  const T b1 = dot(tvec, pvec) * inv_det;
  const Vec3<T> qvec = cross(tvec, e1);
  const T b2 = dot(d, qvec) * inv_det;
  const T t = dot(e2, qvec) * inv_det;
  // The position is the ray's, not the barycentric interpolation's (the same point in value): the
  // interpolation is not computed, which in an adjoint pass would be tape operations for nothing.
  SurfaceHit<T> h = surface_attributes(scene, state, mesh, tri, b1, b2, T(1.0) - b1 - b2);
  h.t = t;
  h.p = o + d * t;
  return h;
}

/// reintersect for a triangle that nothing moves (its vertices in `still` are those of the T state, without
/// derivatives), through its plane: t from the plane's equation and the barycentrics from the dual basis of
/// its edges, both with constant coefficients. The same hit as Möller–Trumbore's to rounding, with about half
/// its operations on the values that carry derivatives (o, d), each of which an adjoint pass records: what
/// the emitter integrals' re-intersection of a still light does at every light sample.
template <class T>
SurfaceHit<T> reintersect_still(const Scene& scene, const SceneState<T>& state,
                                const SceneState<double>& still, int mesh, int tri, const Vec3<T>& o,
                                const Vec3<T>& d) {
  const auto& idx = scene.meshes[mesh].triangles[tri];
  const auto& P = still.positions[mesh];
  const Vec3d p0 = P[idx[0]], e1 = P[idx[1]] - p0, e2 = P[idx[2]] - p0;
  const Vec3d n = cross(e1, e2);
  const double n2 = dot(n, n);
  const Vec3d a1 = cross(e2, n) / n2, a2 = cross(n, e1) / n2;  // dot(a_i, e_j) = δ_ij, both ⊥ n
  const T t = (T(dot(n, p0)) - dot(Vec3<T>(n), o)) / dot(Vec3<T>(n), d);
  const Vec3<T> y = o + d * t;
  const Vec3<T> r = y - Vec3<T>(p0);
  const T b1 = dot(r, Vec3<T>(a1)), b2 = dot(r, Vec3<T>(a2));
  SurfaceHit<T> h = surface_attributes(scene, state, mesh, tri, b1, b2, T(1.0) - b1 - b2);
  h.t = t;
  h.p = y;
  return h;
}

}  // namespace vg
