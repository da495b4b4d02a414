#pragma once
// The path tracer, written once and templated on the scalar type T (docs/design.md § Three path loops).
// Next-event estimation and BSDF sampling combined with multiple importance sampling (power heuristic); every
// pdf and MIS weight is computed in T on the same path so the weights sum to one at every θ, not only at θ₀.
//
// Up to kBatch paths (samples of one pixel) advance together, one segment at a time, so that each segment's
// rays and shadow rays are one Embree packet (Accel::intersect / occluded on arrays): four incoherent rays
// in a packet cost about as much as 2.7 single ones (bench_embree.cpp). Each path reads only its own random
// numbers and is shaded exactly as it would be alone.
//
// With T a Jet and the scene's values given in double, a path that carries no derivative yet and hits a mesh
// the parameter does not move is constant in θ at that vertex: it is shaded in double there (most of naive's
// paths, when θ moves one object), which gives the Jet's value without computing its zero derivative
// (evaluate_in_double_where, render/constant_in_theta.h).
#include <algorithm>
#include <boost/container/static_vector.hpp>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "render/camera.h"
#include "render/constant_in_theta.h"
#include "render/emitters.h"
#include "render/pixel_filter.h"
#include "render/shading.h"
#include "scene/accel.h"

namespace vg {

template <class T>
class PathTracer {
 public:
  static constexpr int kBatch = 4;
  /// Whether paths may be shaded in double while T is a Jet.
  static constexpr bool kMixed = !std::is_same_v<T, double>;

  /// state0, when given, is `state` in double (values_of(state)): with T a Jet, a path that has met only
  /// meshes the parameter does not move carries no derivative, and its vertices are then shaded in double
  /// (the value the Jet would compute, without its derivative half). Without it every path is shaded in T.
  PathTracer(const Scene& scene, const SceneState<T>& state, const Accel& accel, const PixelFilter& filter,
             const SceneState<double>* state0 = nullptr)
      : scene_(scene), state_(state), accel_(accel), filter_(filter) {
    if constexpr (kMixed) {
      if (!state0 || !only_geometry_moves(state)) return;
      moves_ = moving_meshes(state);
      // A light sample from a vertex in double must not miss a moving emitter's derivative.
      for (const Emitter& e : scene.emitters)
        if (e.is_area() && moves_[e.mesh]) return;
      state0_ = state0;
    }
  }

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

  /// Radiance arriving at origins[k] from direction −dirs[k] (unit) for count ≤ kBatch paths at once, path k
  /// with rngs[k]. first_depth is the number of path segments already used before these rays (0 for camera
  /// rays): it counts against max_depth, and the emission found by the first ray is taken whole (no MIS), as
  /// for a camera ray. With first_hits, what each path's first ray met goes to first_hits[k] (edge
  /// sampling's side rays weigh the emission they find there).
  void radiance(const Vec3<T>* origins, const Vec3<T>* dirs, const SampleRng* rngs, int count, Vec3<T>* L,
                uint64_t& rays, int first_depth = 0, RayHit* first_hits = nullptr) const {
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
      if (first_hits && depth == first_depth)
        for (int i = 0; i < n_live; ++i) first_hits[live[i]] = rh[i];

      // Emission found by this segment, and the next-event estimation rays of the paths that go on. A path
      // without derivatives so far that hit a still mesh makes its vertex in double (v0), the others in T.
      boost::container::static_vector<Vertex<T>, kBatch> v;  // only the vertices made are constructed
      boost::container::static_vector<Vertex<double>, kBatch> v0;
      Ray shadow[kBatch];
      int shadow_of[kBatch], n_shadow = 0;  // index into v, or −1 − index into v0
      for (int i = 0; i < n_live; ++i) {
        const int k = live[i];
        const bool constant = constant_path(origin[k], dir[k], beta[k], prev_bsdf_pdf[k]) &&
                              (!rh[i].hit() || !moves_[rh[i].mesh]);
        if (!rh[i].hit()) {
          evaluate_in_double_where<T>(constant, [&](auto tag) {
            using U = decltype(tag);
            L[k] += Vec3<T>(in_scalar<U>(beta[k]) *
                            environment_radiance_mis(scene_, state_of<U>(), in_scalar<U>(dir[k]), mis,
                                                     in_scalar<U>(prev_bsdf_pdf[k]), 1));
          });
          continue;
        }
        // The vertex in U (its emission, its light sample's shadow ray); encode(j) is what shadow_of records
        // for entry j of its list.
        auto make_vertex = [&](auto& vertices, const auto& hit, const auto& wo_world, const auto& b,
                               const auto& prev_pdf, auto encode) {
          using U = std::decay_t<decltype(prev_pdf)>;
          L[k] += Vec3<T>(b * area_emission_mis(scene_, state_of<U>(), hit, wo_world, mis, prev_pdf, 1));
          // Path length in segments so far is depth + 1; one more vertex would make depth + 2.
          const int material = scene_.meshes[rh[i].mesh].material;
          if (depth + 2 > max_depth || material < 0) return;
          const auto& x = vertices.emplace_back(*this, k, material, hit, wo_world, rngs[k], depth);
          if (!x.es.valid || !geometry_allows(bsdf_of<U>(material, x.hit), x.sf.ng, wo_world, x.es.wi))
            return;
          const std::optional<Ray> r = shadow_ray_towards(x.hit, x.sf, value(x.es.wi), value(x.es.distance));
          if (!r) return;
          shadow[n_shadow] = *r;
          shadow_of[n_shadow++] = encode(int(vertices.size()) - 1);
        };
        evaluate_in_double_where<T>(constant, [&](auto tag) {
          using U = decltype(tag);
          const SurfaceHit<U> hit = reintersect(scene_, state_of<U>(), rh[i].mesh, rh[i].triangle,
                                                in_scalar<U>(origin[k]), in_scalar<U>(dir[k]));
          if constexpr (std::is_same_v<U, T>)
            make_vertex(v, hit, -in_scalar<U>(dir[k]), beta[k], prev_bsdf_pdf[k], [](int j) { return j; });
          else
            make_vertex(v0, hit, -in_scalar<U>(dir[k]), value(beta[k]), value(prev_bsdf_pdf[k]),
                        [](int j) { return -1 - j; });
        });
      }
      bool occluded[kBatch];
      accel_.occluded(shadow, n_shadow, occluded);
      rays += n_shadow;
      for (int j = 0; j < n_shadow; ++j) {
        if (occluded[j]) continue;
        if (shadow_of[j] >= 0) {
          const Vertex<T>& x = v[shadow_of[j]];
          L[x.path] += light_sample_contribution(beta[x.path], x);
        } else if constexpr (kMixed) {
          const Vertex<double>& x = v0[-1 - shadow_of[j]];
          L[x.path] += Vec3<T>(light_sample_contribution(value(beta[x.path]), x));
        }
      }

      // BSDF sampling: the next segment.
      int from_t[kBatch], n_t = 0;  // the paths going on from v; with paths from v0 too, merged below
      int* next = kMixed ? from_t : live;
      for (const Vertex<T>& x : v)
        if (continue_path(x, dir[x.path], beta[x.path], prev_bsdf_pdf[x.path], origin[x.path], rngs, depth))
          next[n_t++] = x.path;
      n_live = n_t;
      if constexpr (kMixed) {
        int from_0[kBatch], n_0 = 0;
        for (const Vertex<double>& x : v0) {
          const int k = x.path;
          Vec3d b = value(beta[k]), o, d = value(dir[k]);
          double pdf;
          if (!continue_path(x, d, b, pdf, o, rngs, depth)) continue;
          beta[k] = Vec3<T>(b), prev_bsdf_pdf[k] = T(pdf), origin[k] = Vec3<T>(o), dir[k] = Vec3<T>(d);
          from_0[n_0++] = k;
        }
        // The paths in their order (as one list in T would keep them), whichever list they came from.
        n_live = int(std::merge(from_t, from_t + n_t, from_0, from_0 + n_0, live) - live);
      }
    }
  }

 private:
  // A path's vertex between its segment's packet and the next: the hit, its frame and its light sample, in
  // U = T, or in double for a path without derivatives.
  template <class U>
  struct Vertex {
    Vertex(const PathTracer& tracer, int path, int material, const SurfaceHit<U>& hit,
           const Vec3<U>& wo_world, const SampleRng& rng, int depth)
        : path(path),
          material(material),
          hit(hit),
          sf(shading_frame(tracer.bsdf_of<U>(material, hit), hit, wo_world)),
          es(sample_emitter(tracer.scene_, tracer.state_of<U>(), hit.p, rng, dims::bounce(depth, 0))) {}
    int path, material;
    SurfaceHit<U> hit;
    ShadingFrame<U> sf;
    EmitterSample<U> es;
  };

  // Whether a path arriving with these quantities may be shaded in double (state0 given, none carries a
  // derivative); the caller adds that its hit is on a still mesh.
  bool constant_path(const Vec3<T>& origin, const Vec3<T>& dir, const Vec3<T>& beta,
                     const T& prev_pdf) const {
    if constexpr (!kMixed) {
      return false;
    } else {
      return state0_ && !has_derivative(origin) && !has_derivative(dir) && !has_derivative(beta) &&
             !has_derivative(prev_pdf);
    }
  }

  // The light sample of x, unoccluded, weighted against BSDF sampling: what it adds to the path of weight
  // beta.
  template <class U>
  Vec3<U> light_sample_contribution(const Vec3<U>& beta, const Vertex<U>& x) const {
    const Bsdf<U> bsdf = bsdf_of<U>(x.material, x.hit);
    const Vec3<U> wi = x.sf.frame.to_local(x.es.wi);
    const Vec3<U> f = bsdf.eval(x.sf.wo, wi);
    U w(1.0);
    if (!x.es.delta) w = power_heuristic(x.es.pdf, bsdf.pdf(x.sf.wo, wi));
    return beta * f * x.es.radiance * (w / x.es.pdf);
  }

  // Samples the BSDF at x for the path's next segment: updates its weight beta, the pdf for MIS, and its ray
  // (origin, dir: dir is the segment that arrived at x on entry). False when the path ends.
  template <class U>
  bool continue_path(const Vertex<U>& x, Vec3<U>& dir, Vec3<U>& beta, U& prev_pdf, Vec3<U>& origin,
                     const SampleRng* rngs, int depth) const {
    const SampleRng& rng = rngs[x.path];
    const Bsdf<U> bsdf = bsdf_of<U>(x.material, x.hit);
    BsdfSample<U> bs = bsdf.sample(x.sf.wo, rng.get(dims::bounce(depth, dims::kBsdfLobe)),
                                   rng.get(dims::bounce(depth, dims::kBsdfDirection)),
                                   rng.get(dims::bounce(depth, dims::kBsdfDirection + 1)));
    if (!bs.valid) return false;
    const Vec3<U> wi_world = x.sf.frame.to_world(bs.wi);
    if (!geometry_allows(bsdf, x.sf.ng, -dir, wi_world)) return false;
    beta *= bs.weight;
    prev_pdf = bs.pdf;
    origin = x.sf.origin_towards(x.hit.p, wi_world);
    dir = wi_world;
    return true;
  }

  // The scene in U: the state in T, or the θ₀ state in double.
  template <class U>
  const SceneState<U>& state_of() const {
    if constexpr (std::is_same_v<U, T>)
      return state_;
    else
      return *state0_;
  }

  template <class U>
  Bsdf<U> bsdf_of(int material, const SurfaceHit<U>& hit) const {
    return Bsdf<U>(scene_.materials[material].type, state_of<U>().materials[material], hit.u, hit.v);
  }

  const Scene& scene_;
  const SceneState<T>& state_;
  const Accel& accel_;
  const PixelFilter& filter_;
  const SceneState<double>* state0_ = nullptr;  ///< set when paths without derivatives are shaded in double
  std::vector<char> moves_;                     ///< per mesh, whether θ moves it (with state0_)
};

}  // namespace vg
