#pragma once
// What every integrator does at a surface hit, shared by the plain path tracer and the reparameterized one:
// orient the frame, keep light on the right side of the geometric normal, offset rays, weight strategies.
#include <algorithm>
#include <cmath>
#include <optional>

#include "render/bsdf.h"
#include "scene/accel.h"
#include "scene/reintersect.h"

namespace vg {

/// Distance to push a ray origin off a surface so it does not hit the surface it leaves.
inline double ray_offset(const Vec3d& p) {
  return 1e-4 * (1.0 + std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));
}

/// The local frame at a hit, seen from wo_world.
template <class T>
struct ShadingFrame {
  Vec3<T> ng, ns;  ///< geometric and shading normal, flipped towards wo for two-sided materials
  Frame<T> frame;  ///< around ns
  Vec3<T> wo;      ///< wo in the local frame
  double offset = 0;

  /// A ray origin just off the surface on the side that dir leaves towards (detached offset).
  Vec3<T> origin_towards(const Vec3<T>& p, const Vec3<T>& dir) const {
    const double side = value(dot(ng, dir)) > 0 ? 1.0 : -1.0;
    return p + Vec3<T>(value(ng) * (offset * side));
  }
};

template <class T>
ShadingFrame<T> shading_frame(const Bsdf<T>& bsdf, const SurfaceHit<T>& hit, const Vec3<T>& wo_world) {
  ShadingFrame<T> s;
  s.ng = hit.ng, s.ns = hit.ns;
  if (bsdf.two_sided() && value(dot(s.ng, wo_world)) < 0) s.ng = -s.ng, s.ns = -s.ns;
  if (value(dot(s.ns, s.ng)) < 0) s.ns = -s.ns;
  s.frame = Frame<T>(s.ns);
  s.wo = s.frame.to_local(wo_world);
  s.offset = ray_offset(value(hit.p));
  return s;
}

/// A frame found in double as a frame in T, without derivatives.
template <class T>
ShadingFrame<T> lift_frame(const ShadingFrame<double>& f) {
  ShadingFrame<T> o;
  o.ng = Vec3<T>(f.ng), o.ns = Vec3<T>(f.ns);
  o.frame.s = Vec3<T>(f.frame.s), o.frame.t = Vec3<T>(f.frame.t), o.frame.n = Vec3<T>(f.frame.n);
  o.wo = Vec3<T>(f.wo);
  o.offset = f.offset;
  return o;
}

/// The shadow ray from the hit to the light point `distance` away along unit dir (infinite: the environment,
/// along dir). It leaves from the offset origin and aims at the light point itself, ending ray_offset short
/// of it: a ray that kept dir from the offset origin would run parallel to its aim, and at a grazing angle it
/// meets the emitter's own surface before it ends (a small light over a wide floor went dark from 50° off
/// its normal). None when the light point lies within the offsets (it then counts as blocked).
template <class T>
std::optional<Ray> shadow_ray_towards(const SurfaceHit<T>& hit, const ShadingFrame<T>& sf, const Vec3d& dir,
                                      double distance) {
  const Vec3d origin = value(sf.origin_towards(hit.p, Vec3<T>(dir)));
  if (!std::isfinite(distance)) return Ray{origin, dir, 0, 1e30};
  const Vec3d light = value(hit.p) + dir * distance;
  const Vec3d to = light - origin;
  const double length_to = length(to);
  const double tmax = length_to - ray_offset(light);
  if (!(tmax > 0)) return std::nullopt;
  return Ray{origin, to / length_to, 0, tmax};
}

/// Reflection must stay on the side of the geometric normal it came from, transmission must cross it:
/// shading normals would otherwise leak light through surfaces.
template <class T>
bool geometry_allows(const Bsdf<T>& bsdf, const Vec3<T>& ng, const Vec3<T>& wo, const Vec3<T>& wi) {
  double a = value(dot(ng, wo)), b = value(dot(ng, wi));
  if (bsdf.two_sided()) return a > 0 && b > 0;
  return a * b != 0;
}

}  // namespace vg
