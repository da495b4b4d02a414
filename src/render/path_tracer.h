#pragma once
// The path tracer, written once and templated on the scalar type T (DESIGN.md). Next-event estimation and
// BSDF sampling combined with multiple importance sampling (power heuristic); every pdf and MIS weight is
// computed in T on the same path so the weights sum to one at every θ, not only at θ₀.
//
// Up to kBatch paths (samples of one pixel) advance together, one segment at a time, so that each segment's
// rays and shadow rays are one Embree packet (Accel::intersect / occluded on arrays): four incoherent rays
// in a packet cost about as much as 2.7 single ones (bench_embree.cpp). Each path reads only its own random
// numbers and is shaded exactly as it would be alone.
#include <boost/container/static_vector.hpp>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "render/camera.h"
#include "render/emitters.h"
#include "render/pixel_filter.h"
#include "render/shading.h"
#include "scene/accel.h"

namespace vg {

template <class T>
class PathTracer {
 public:
  static constexpr int kBatch = 4;

  PathTracer(const Scene& scene, const SceneState<T>& state, const Accel& accel, const PixelFilter& filter)
      : scene_(scene), state_(state), accel_(accel), filter_(filter) {}

  /// count ≤ kBatch samples of pixel (px, py), one per rng: radiance times the filter importance-sampling
  /// weight, in out[0 … count).
  void sample_pixel(int px, int py, const SampleRng* rngs, int count, Vec3<T>* out, uint64_t& rays) const {
    const Camera& cam = scene_.camera;
    Vec3<T> origin[kBatch], dir[kBatch];
    double weight[kBatch];
    for (int k = 0; k < count; ++k) {
      const PixelFilter::Sample fs = filter_.sample(rngs[k].get(dims::kFilterX), rngs[k].get(dims::kFilterY));
      origin[k] = state_.camera.origin;
      dir[k] = Vec3<T>(camera_direction(state_.camera, cam, px + 0.5 + fs.dx, py + 0.5 + fs.dy));
      weight[k] = fs.weight;
    }
    radiance(origin, dir, rngs, count, out, rays);
    for (int k = 0; k < count; ++k) out[k] *= T(weight[k]);
  }

  /// One sample of pixel (px, py).
  Vec3<T> sample_pixel(int px, int py, const SampleRng& rng, uint64_t& rays) const {
    Vec3<T> out;
    sample_pixel(px, py, &rng, 1, &out, rays);
    return out;
  }

  /// Radiance arriving at origin from direction -dir (dir unit). first_depth is the number of path segments
  /// already used before this ray (0 for camera rays): it counts against max_depth, and the emission found by
  /// this first ray is taken whole (no MIS), as for a camera ray.
  Vec3<T> radiance(const Vec3<T>& origin, const Vec3<T>& dir, const SampleRng& rng, uint64_t& rays,
                   int first_depth = 0) const {
    Vec3<T> out;
    radiance(&origin, &dir, &rng, 1, &out, rays, first_depth);
    return out;
  }

  /// radiance() of count ≤ kBatch paths at once, path k from origins[k] along dirs[k] with rngs[k].
  void radiance(const Vec3<T>* origins, const Vec3<T>* dirs, const SampleRng* rngs, int count, Vec3<T>* L,
                uint64_t& rays, int first_depth = 0) const {
    if (count > kBatch) throw std::logic_error("PathTracer::radiance: more paths than one batch holds");
    const int max_depth = scene_.render.max_depth;
    Vec3<T> origin[kBatch], dir[kBatch], beta[kBatch];
    T prev_bsdf_pdf[kBatch];
    int live[kBatch], n_live = count;  // the paths still going, in order
    for (int k = 0; k < count; ++k) {
      origin[k] = origins[k], dir[k] = dirs[k], beta[k] = Vec3<T>(T(1.0)), prev_bsdf_pdf[k] = T(0.0);
      L[k] = Vec3<T>();
      live[k] = k;
    }
    for (int depth = first_depth; n_live > 0; ++depth) {
      const bool mis = depth > first_depth;
      Ray ray[kBatch];
      RayHit rh[kBatch];
      for (int i = 0; i < n_live; ++i) ray[i] = Ray{value(origin[live[i]]), value(dir[live[i]])};
      accel_.intersect(ray, n_live, rh);
      rays += n_live;

      // Emission found by this segment, and the next-event estimation rays of the paths that go on.
      boost::container::static_vector<Vertex, kBatch> v;  // only the vertices made are constructed
      Ray shadow[kBatch];
      int shadow_of[kBatch], n_shadow = 0;
      for (int i = 0; i < n_live; ++i) {
        const int k = live[i];
        if (!rh[i].hit()) {
          L[k] += beta[k] * environment_radiance_mis(scene_, state_, dir[k], mis, prev_bsdf_pdf[k], 1);
          continue;
        }
        const SurfaceHit<T> hit = reintersect(scene_, state_, rh[i].mesh, rh[i].triangle, origin[k], dir[k]);
        const Vec3<T> wo_world = -dir[k];
        L[k] += beta[k] * area_emission_mis(scene_, state_, hit, wo_world, mis, prev_bsdf_pdf[k], 1);
        // Path length in segments so far is depth + 1; one more vertex would make depth + 2.
        const int material = scene_.meshes[rh[i].mesh].material;
        if (depth + 2 > max_depth || material < 0) continue;
        const Vertex& x = v.emplace_back(*this, k, material, hit, wo_world, rngs[k], depth);
        if (!x.es.valid || !geometry_allows(bsdf_of(material), x.sf.ng, wo_world, x.es.wi)) continue;
        ++rays;
        const std::optional<Ray> r = shadow_ray_towards(x.hit, x.sf, value(x.es.wi), value(x.es.distance));
        if (!r) continue;
        shadow[n_shadow] = *r;
        shadow_of[n_shadow++] = int(v.size()) - 1;
      }
      bool occluded[kBatch];
      accel_.occluded(shadow, n_shadow, occluded);
      for (int j = 0; j < n_shadow; ++j) {
        if (occluded[j]) continue;
        const Vertex& x = v[shadow_of[j]];
        const Bsdf<T> bsdf = bsdf_of(x.material);
        const Vec3<T> wi = x.sf.frame.to_local(x.es.wi);
        const Vec3<T> f = bsdf.eval(x.sf.wo, wi);
        T w(1.0);
        if (!x.es.delta) w = power_heuristic(x.es.pdf, bsdf.pdf(x.sf.wo, wi));
        L[x.path] += beta[x.path] * f * x.es.radiance * (w / x.es.pdf);
      }

      // BSDF sampling: the next segment.
      n_live = 0;
      for (const Vertex& x : v) {
        const int k = x.path;
        const SampleRng& rng = rngs[k];
        const Bsdf<T> bsdf = bsdf_of(x.material);
        BsdfSample<T> bs = bsdf.sample(x.sf.wo, rng.get(dims::bounce(depth, dims::kBsdfLobe)),
                                       rng.get(dims::bounce(depth, dims::kBsdfDirection)),
                                       rng.get(dims::bounce(depth, dims::kBsdfDirection + 1)));
        if (!bs.valid) continue;
        const Vec3<T> wi_world = x.sf.frame.to_world(bs.wi);
        if (!geometry_allows(bsdf, x.sf.ng, -dir[k], wi_world)) continue;
        beta[k] *= bs.weight;
        prev_bsdf_pdf[k] = bs.pdf;
        origin[k] = x.sf.origin_towards(x.hit.p, wi_world);
        dir[k] = wi_world;
        live[n_live++] = k;
      }
    }
  }

 private:
  // A path's vertex between its segment's packet and the next: the hit, its frame and its light sample.
  struct Vertex {
    Vertex(const PathTracer& tracer, int path, int material, const SurfaceHit<T>& hit,
           const Vec3<T>& wo_world, const SampleRng& rng, int depth)
        : path(path),
          material(material),
          hit(hit),
          sf(shading_frame(tracer.bsdf_of(material), hit, wo_world)),
          es(sample_emitter(tracer.scene_, tracer.state_, hit.p, rng, dims::bounce(depth, 0))) {}
    int path, material;
    SurfaceHit<T> hit;
    ShadingFrame<T> sf;
    EmitterSample<T> es;
  };

  Bsdf<T> bsdf_of(int material) const {
    return Bsdf<T>(scene_.materials[material].type, state_.materials[material]);
  }

  const Scene& scene_;
  const SceneState<T>& state_;
  const Accel& accel_;
  const PixelFilter& filter_;
};

}  // namespace vg
