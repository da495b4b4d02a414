#pragma once
// Choosing the point whose motion the reparameterization follows (paper App. C, Fig. 13): among the hits of
// the auxiliary rays of one integral, a point that likely lies on the occluding object.
#include <optional>
#include <span>
#include <type_traits>

#include "core/vec3.h"

namespace vg {

/// What one auxiliary ray found (positions and normals in T so that the chosen point carries derivatives).
template <class T>
struct AuxHit {
  bool hit = false;
  int object = -1;
  Vec3<T> p;  ///< hit position
  Vec3<T> n;  ///< unit geometric normal
};

/// Normals closer than this to parallel (|n0 · n1| > 1 − ε) are treated as parallel planes (Fig. 13).
constexpr double kParallelNormals = 1e-3;

/// Relative distance to a tangent plane below which a point counts as lying in it.
constexpr double kCoplanarTolerance = 1e-3;

/// Which case of Fig. 13 decided (for tests and statistics).
enum class OccluderCase {
  kNone,
  kSingleObject,
  kFirstMasksSecond,
  kSecondMasksFirst,
  kParallel,
  kPlaneIntersection,
  kSilhouette  ///< the pixel integral's point at the silhouette its probes found (footprint_silhouette)
};

template <class T>
struct OccluderChoice {
  OccluderCase which = OccluderCase::kNone;
  Vec3<T> p;
};

/// Whether at least two rays hit, none missed, and every hit lies on one plane of one object (parallel
/// normals, coplanar points). No silhouette, crease or border of that object lies between them then, so the
/// kernel holds none of its discontinuities; following the point would instead drag the static ones drawn on
/// it (a still occluder's shadow, a still light's reflection) wherever the surface slides within its plane,
/// as a receiver translating under a still occluder does, and those would then move in the reparameterized
/// integral with no boundary term for them.
template <class T>
bool on_one_plane(std::span<const AuxHit<T>> hits) {
  if (hits.size() < 2) return false;
  const AuxHit<T>& h0 = hits[0];
  if (!h0.hit) return false;
  const Vec3d p0 = value(h0.p), n0 = value(h0.n);
  for (const auto& h : hits.subspan(1)) {
    if (!h.hit || h.object != h0.object) return false;
    const Vec3d p = value(h.p);
    if (std::abs(dot(n0, value(h.n))) <= 1 - kParallelNormals) return false;
    if (std::abs(dot(n0, p - p0)) > kCoplanarTolerance * length(p - p0)) return false;
  }
  return true;
}

/// Selection for pixel and BSDF integrals, seen from x: ray 0's hit (or the first hit) and a hit on a
/// different object. One object only: its
/// point. Otherwise tangent planes decide: if x and the second point lie on opposite sides of the first
/// point's plane, the first surface masks the second (and vice versa); nearly parallel planes keep the first
/// point; otherwise the objects interpenetrate and P is where the two planes meet the plane through x and
/// both points (an implicit edge).
template <class T>
OccluderChoice<T> choose_occluder(const Vec3<T>& x, std::span<const AuxHit<std::type_identity_t<T>>> hits) {
  OccluderChoice<T> out;
  const AuxHit<T>* first = nullptr;
  const AuxHit<T>* second = nullptr;
  for (const auto& h : hits)
    if (h.hit && !first) first = &h;
  if (!first) return out;
  for (const auto& h : hits)
    if (h.hit && h.object != first->object) {
      second = &h;
      break;
    }
  out.p = first->p;
  if (!second) {
    out.which = OccluderCase::kSingleObject;
    return out;
  }
  const Vec3d xv = value(x), p0 = value(first->p), p1 = value(second->p);
  const Vec3d n0 = value(first->n), n1 = value(second->n);
  // q is behind the plane (p, n) as seen from x when x and q lie strictly on opposite sides of it; points
  // within a relative tolerance of the plane (coplanar neighbours) are not masked.
  auto behind = [&](const Vec3d& p, const Vec3d& n, const Vec3d& q) {
    const double side_x = dot(n, xv - p), side_q = dot(n, q - p);
    return std::abs(side_q) > kCoplanarTolerance * length(q - p) && (side_x > 0) != (side_q > 0);
  };
  const bool first_masks = behind(p0, n0, p1);
  const bool second_masks = behind(p1, n1, p0);
  if (first_masks && !second_masks) {
    out.which = OccluderCase::kFirstMasksSecond;
    return out;
  }
  if (second_masks && !first_masks) {
    out.which = OccluderCase::kSecondMasksFirst;
    out.p = second->p;
    return out;
  }
  if (first_masks && second_masks) {  // each behind the other's plane: the nearer surface occludes
    const bool nearer_first = length_squared(p0 - xv) <= length_squared(p1 - xv);
    out.which = nearer_first ? OccluderCase::kFirstMasksSecond : OccluderCase::kSecondMasksFirst;
    if (!nearer_first) out.p = second->p;
    return out;
  }
  if (std::abs(dot(n0, n1)) > 1 - kParallelNormals) {
    out.which = OccluderCase::kParallel;
    return out;
  }
  // Intersection of three planes: tangent plane 0, tangent plane 1, and the plane through x, p0, p1 (in T).
  const Vec3<T> m = cross(first->p - x, second->p - x);
  if (!(value(length(m)) > 0)) {
    out.which = OccluderCase::kParallel;
    return out;
  }
  const Vec3<T>& a = first->n;
  const Vec3<T>& b = second->n;
  const T da = dot(a, first->p), db = dot(b, second->p), dm = dot(m, x);
  const T det = dot(a, cross(b, m));
  if (!(std::abs(value(det)) > 1e-12 * value(length(m)))) {
    out.which = OccluderCase::kParallel;
    return out;
  }
  out.p = (cross(b, m) * da + cross(m, a) * db + cross(a, b) * dm) / det;
  out.which = OccluderCase::kPlaneIntersection;
  return out;
}

/// Emitter integrals: the mean of the occluded shadow-ray hits but hits[skip] (what the public implementation
/// did); the light itself needs no tracking since smooth emitters have no discontinuity of their own (paper
/// §6).
template <class T>
std::optional<Vec3<T>> mean_of_occluders(std::span<const AuxHit<std::type_identity_t<T>>> hits,
                                         int skip = -1) {
  Vec3<T> sum;
  int n = 0;
  for (int k = 0; k < int(hits.size()); ++k)
    if (k != skip && hits[k].hit) sum += hits[k].p, ++n;
  if (n == 0) return std::nullopt;
  return sum / T(double(n));
}

/// Emitter integrals, grazing variant: of the occluded shadow rays but hits[skip] (directions dirs[k]), the
/// hit whose surface is most nearly tangent to its ray (smallest |n · ω|). On a smooth occluder that is the
/// sampled point nearest the silhouette, whose motion the silhouette's follows even where the object's points
/// move differently from each other: under a scale or rotation, or when the light is wide enough that points
/// deep inside the occluder's outline are sampled (the mean of those moves more slowly than the outline under
/// a scale).
template <class T>
std::optional<Vec3<T>> most_grazing_occluder(std::span<const AuxHit<std::type_identity_t<T>>> hits,
                                             std::span<const Vec3d> dirs, int skip = -1) {
  int best = -1;
  double best_cos = 2;
  for (int k = 0; k < int(hits.size()); ++k)
    if (k != skip && hits[k].hit) {
      const double c = std::abs(dot(value(hits[k].n), dirs[k]));
      if (c < best_cos) best_cos = c, best = int(k);
    }
  if (best < 0) return std::nullopt;
  return hits[best].p;
}

}  // namespace vg
