#pragma once
// The path tracer, written once and templated on the scalar type T (DESIGN.md). Next-event estimation and
// BSDF sampling combined with multiple importance sampling (power heuristic); every pdf and MIS weight is
// computed in T on the same path so the weights sum to one at every θ, not only at θ₀.
#include <cmath>

#include "render/camera.h"
#include "render/emitters.h"
#include "render/pixel_filter.h"
#include "render/shading.h"
#include "scene/accel.h"

namespace vg {

template <class T>
class PathTracer {
 public:
  PathTracer(const Scene& scene, const SceneState<T>& state, const Accel& accel, const PixelFilter& filter)
      : scene_(scene), state_(state), accel_(accel), filter_(filter) {}

  /// One sample of pixel (px, py): radiance times the filter importance-sampling weight.
  Vec3<T> sample_pixel(int px, int py, const SampleRng& rng, uint64_t& rays) const {
    const Camera& cam = scene_.camera;
    PixelFilter::Sample fs = filter_.sample(rng.get(dims::kFilterX), rng.get(dims::kFilterY));
    const Vec3d dir = camera_direction(state_.camera, cam, px + 0.5 + fs.dx, py + 0.5 + fs.dy);
    return radiance(state_.camera.origin, Vec3<T>(dir), rng, rays) * T(fs.weight);
  }

  /// Radiance arriving at origin from direction -dir (dir unit). first_depth is the number of path segments
  /// already used before this ray (0 for camera rays): it counts against max_depth, and the emission found by
  /// this first ray is taken whole (no MIS), as for a camera ray.
  Vec3<T> radiance(Vec3<T> origin, Vec3<T> dir, const SampleRng& rng, uint64_t& rays,
                   int first_depth = 0) const {
    const int max_depth = scene_.render.max_depth;
    Vec3<T> L, beta(T(1.0));
    T prev_bsdf_pdf(0.0);
    double tmin = 0;
    for (int depth = first_depth;; ++depth) {
      const bool mis = depth > first_depth;
      ++rays;
      RayHit rh = accel_.intersect(value(origin), value(dir), tmin);
      if (!rh.hit()) {
        L += beta * environment_radiance_mis(scene_, state_, dir, mis, prev_bsdf_pdf, 1);
        break;
      }
      SurfaceHit<T> hit = reintersect(scene_, state_, rh.mesh, rh.triangle, origin, dir);
      const Mesh& mesh = scene_.meshes[rh.mesh];
      const Vec3<T> wo_world = -dir;
      L += beta * area_emission_mis(scene_, state_, hit, wo_world, mis, prev_bsdf_pdf, 1);
      // Path length in segments so far is depth + 1; one more vertex would make depth + 2.
      if (depth + 2 > max_depth || mesh.material < 0) break;

      const Bsdf<T> bsdf(scene_.materials[mesh.material].type, state_.materials[mesh.material]);
      const ShadingFrame<T> sf = shading_frame(bsdf, hit, wo_world);
      const Vec3<T>& ng = sf.ng;
      const Frame<T>& frame = sf.frame;
      const Vec3<T>& wo = sf.wo;
      const double offset = sf.offset;

      // Next-event estimation.
      EmitterSample<T> es = sample_emitter(scene_, state_, hit.p, rng, dims::bounce(depth, 0));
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
      origin = sf.origin_towards(hit.p, wi_world);
      dir = wi_world;
      tmin = 0;
    }
    return L;
  }

 private:
  const Scene& scene_;
  const SceneState<T>& state_;
  const Accel& accel_;
  const PixelFilter& filter_;
};

}  // namespace vg
