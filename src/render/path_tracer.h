#pragma once
// The path tracer, written once and templated on the scalar type T (DESIGN.md). Next-event estimation and
// BSDF sampling combined with multiple importance sampling (power heuristic); every pdf and MIS weight is
// computed in T on the same path so the weights sum to one at every θ, not only at θ₀.
#include <cmath>

#include "render/bsdf.h"
#include "render/emitters.h"
#include "render/pixel_filter.h"
#include "scene/accel.h"

namespace vg {

template <class T>
inline T power_heuristic(const T& a, const T& b) {
  T a2 = a * a, b2 = b * b;
  return a2 / (a2 + b2);
}

/// Distance to push a ray origin off a surface so it does not hit the surface it leaves.
inline double ray_offset(const Vec3d& p) {
  return 1e-4 * (1.0 + std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));
}

template <class T>
class PathTracer {
 public:
  PathTracer(const Scene& scene, const SceneState<T>& state, const Accel& accel, const PixelFilter& filter)
      : scene_(scene), state_(state), accel_(accel), filter_(filter) {}

  /// One sample of pixel (px, py): radiance times the filter importance-sampling weight.
  Vec3<T> sample_pixel(int px, int py, const SampleRng& rng, uint64_t& rays) const {
    const Camera& cam = scene_.camera;
    PixelFilter::Sample fs = filter_.sample(rng.get(dims::kFilterX), rng.get(dims::kFilterY));
    const double fx = px + 0.5 + fs.dx, fy = py + 0.5 + fs.dy;
    const double sx = 2 * fx / cam.width - 1, sy = 1 - 2 * fy / cam.height;
    const CameraState<T>& c = state_.camera;
    Vec3d dir = normalize(c.forward + c.right * (sx * c.tan_half_fov_x) + c.up * (sy * c.tan_half_fov_y));
    return radiance(c.origin, Vec3<T>(dir), rng, rays) * T(fs.weight);
  }

  /// Radiance arriving at origin from direction -dir (dir unit).
  Vec3<T> radiance(Vec3<T> origin, Vec3<T> dir, const SampleRng& rng, uint64_t& rays) const {
    const int max_depth = scene_.render.max_depth;
    Vec3<T> L, beta(T(1.0));
    T prev_bsdf_pdf(0.0);
    double tmin = 0;
    for (int depth = 0;; ++depth) {
      ++rays;
      RayHit rh = accel_.intersect(value(origin), value(dir), tmin);
      if (!rh.hit()) {
        add_environment(L, beta, dir, depth, prev_bsdf_pdf);
        break;
      }
      SurfaceHit<T> hit = reintersect(scene_, state_, rh.mesh, rh.triangle, origin, dir);
      const Mesh& mesh = scene_.meshes[rh.mesh];
      const Vec3<T> wo_world = -dir;
      if (mesh.emitter >= 0) {
        const Emitter& e = scene_.emitters[mesh.emitter];
        Vec3<T> Le = area_radiance(e, state_.emitters[mesh.emitter], hit, wo_world);
        if (value(max_component(Le)) > 0) {
          T w(1.0);
          if (depth > 0) {
            T light_pdf = area_emitter_pdf(scene_, e, hit, hit.t * hit.t, abs(dot(hit.ng, wo_world)));
            w = power_heuristic(prev_bsdf_pdf, light_pdf);
          }
          L += beta * Le * w;
        }
      }
      // Path length in segments so far is depth + 1; one more vertex would make depth + 2.
      if (depth + 2 > max_depth || mesh.material < 0) break;

      const Bsdf<T> bsdf(scene_.materials[mesh.material].type, state_.materials[mesh.material]);
      Vec3<T> ng = hit.ng, ns = hit.ns;
      if (bsdf.two_sided() && value(dot(ng, wo_world)) < 0) ng = -ng, ns = -ns;
      if (value(dot(ns, ng)) < 0) ns = -ns;
      const Frame<T> frame(ns);
      const Vec3<T> wo = frame.to_local(wo_world);
      const double offset = ray_offset(value(hit.p));

      // Next-event estimation.
      EmitterSample<T> es = sample_emitter(scene_, state_, hit.p, rng, depth);
      if (es.valid && geometry_allows(bsdf, ng, wo_world, es.wi)) {
        const double side = value(dot(ng, es.wi)) > 0 ? 1.0 : -1.0;
        Vec3d shadow_origin = value(hit.p) + value(ng) * (offset * side);
        double tmax = std::isfinite(value(es.distance)) ? value(es.distance) * (1 - 1e-4) - offset : 1e30;
        ++rays;
        if (tmax > 0 && !accel_.occluded(shadow_origin, value(es.wi), 0, tmax)) {
          const Vec3<T> wi = frame.to_local(es.wi);
          Vec3<T> f = bsdf.eval(wo, wi);
          T w(1.0);
          if (!es.delta) w = power_heuristic(es.pdf, bsdf.pdf(wo, wi));
          L += beta * f * es.radiance * (w / es.pdf);
        }
      }

      // BSDF sampling: the next segment.
      BsdfSample<T> bs = bsdf.sample(wo, rng.get(dims::bounce(depth, dims::kBsdfLobe)),
                                     rng.get(dims::bounce(depth, dims::kBsdfDirection)),
                                     rng.get(dims::bounce(depth, dims::kBsdfDirection + 1)));
      if (!bs.valid) break;
      const Vec3<T> wi_world = frame.to_world(bs.wi);
      if (!geometry_allows(bsdf, ng, wo_world, wi_world)) break;
      beta *= bs.weight;
      prev_bsdf_pdf = bs.pdf;
      const double side = value(dot(ng, wi_world)) > 0 ? 1.0 : -1.0;
      origin = hit.p + Vec3<T>(value(ng) * (offset * side));
      dir = wi_world;
      tmin = 0;
    }
    return L;
  }

 private:
  // Reflection must stay on the side of the geometric normal it came from, transmission must cross it:
  // shading normals would otherwise leak light through surfaces.
  static bool geometry_allows(const Bsdf<T>& bsdf, const Vec3<T>& ng, const Vec3<T>& wo, const Vec3<T>& wi) {
    double a = value(dot(ng, wo)), b = value(dot(ng, wi));
    if (bsdf.two_sided()) return a > 0 && b > 0;
    return a * b != 0;
  }

  void add_environment(Vec3<T>& L, const Vec3<T>& beta, const Vec3<T>& dir, int depth,
                       const T& prev_bsdf_pdf) const {
    for (size_t i = 0; i < scene_.emitters.size(); ++i) {
      const Emitter& e = scene_.emitters[i];
      if (!e.is_environment()) continue;
      Vec3<T> Le = environment_radiance(e, state_.emitters[i], dir);
      T w(1.0);
      if (depth > 0)
        w = power_heuristic(prev_bsdf_pdf, T(emitter_choice_probability(scene_)) * environment_pdf(e, dir));
      L += beta * Le * w;
    }
  }

  const Scene& scene_;
  const SceneState<T>& state_;
  const Accel& accel_;
  const PixelFilter& filter_;
};

}  // namespace vg
