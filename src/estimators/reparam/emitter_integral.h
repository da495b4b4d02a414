#pragma once
// The emitter integral (paper §4.3, Eq. 20): next-event estimation with n light samples, each rotated to
// follow the occluders the other samples hit, weighted by W = p(Rω) / p(ω) with p the light's density seen
// from the shading point at θ₀. The emitter convolution (convolved_emitter_integral.h) replaces it when asked
// for and every emitter is a rectangle; the light-border term (light_border_term.h) adds the outline of
// uniform lights that the rotated samples cross.
#include <optional>

#include "estimators/reparam/convolved_emitter_integral.h"
#include "estimators/reparam/light_border_term.h"
#include "estimators/reparam/path_pair.h"
#include "estimators/reparam/reparam_context.h"
#include "render/emitters.h"

namespace vg {

template <class T>
class EmitterIntegral {
 public:
  explicit EmitterIntegral(const ReparamContext<T>& ctx) : ctx_(ctx), convolved_(ctx), border_(ctx) {}

  // Next-event estimation with n light samples, reparameterized by the mean of the occluders they hit.
  void operator()(const Vertex<T>& v, const PathState<T>& s, PathContributions<T>& out,
                  uint64_t& rays) const {
    const SurfaceHit<T>& hit = v.hit;
    const ShadingFrame<T>& sf = v.sf;
    const Detached& at0 = v.at0;
    const int depth = v.depth;
    if (!ctx_.planes.empty()) {
      convolved_(v, s, out, rays);
      return;
    }
    const int n = ctx_.opt.aux_rays;
    Scratch<EmitterSample<double>> samples(n);
    Scratch<AuxHit<T>> occluders(n);
    Scratch<char> visible(n, 0);
    Scratch<Vec3d> dirs(n);  // each occluder slot's shadow-ray direction (the grazing choice reads them)
    Scratch<AuxRay> batch;
    for (int k = 0; k < n; ++k) {
      samples[k] = sample_emitter(ctx_.scene, ctx_.state0, value(hit.p), v.own,
                                  reparam_dims::bounce(depth, reparam_dims::kLightSamples + 4 * k));
      const EmitterSample<double>& es = samples[k];
      dirs[k] = es.wi;
      if (!es.valid || !geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, es.wi)) continue;
      if (const std::optional<Ray> r = shadow_ray_towards(hit, sf, es.wi, es.distance))
        batch.push_back({*r, k});
    }
    Scratch<RayHit> hits(n);
    ctx_.trace_aux_rays(batch, occluders, hits, rays, ReparamContext<T>::AuxNormals::kValueOnly);
    int occluded = 0;
    for (const AuxRay& r : batch) visible[r.slot] = !hits[r.slot].hit(), occluded += hits[r.slot].hit();
    // Sample k follows the occluders the other n − 1 samples hit, and they miss one that covers a fraction q
    // of the light with probability (1 − q)^(n−1); sample k then crosses its outline with no boundary term.
    // In a small light's penumbra that lost a third of the gradient. A sample whose others found no occluder
    // (possible only where at most one sample was occluded) follows the occluders of m search rays instead,
    // shadow rays to points of the lights drawn apart from every sample: its rotation still does not depend
    // on where it landed.
    if (occluded <= 1) {
      const int m = ctx_.opt.light_search_rays;
      occluders.resize(size_t(n + m)), hits.resize(size_t(n + m)), dirs.resize(size_t(n + m));
      Scratch<AuxRay> search;
      for (int j = 0; j < m; ++j) {
        const EmitterSample<double> es = sample_emitter(ctx_.scene, ctx_.state0, value(hit.p), v.own,
                                                        reparam_dims::light_search(depth, j));
        dirs[n + j] = es.wi;
        if (!es.valid || !geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, es.wi)) continue;
        if (const std::optional<Ray> r = shadow_ray_towards(hit, sf, es.wi, es.distance))
          search.push_back({*r, n + j});
      }
      ctx_.trace_aux_rays(search, occluders, hits, rays, ReparamContext<T>::AuxNormals::kValueOnly);
    }
    // Constant in θ when nothing it looks at moves: evaluated in double.
    bool constant = ctx_.constant_vertex(hit, sf, s.beta, s.W) && ctx_.found_only_still(hits);
    for (size_t k = 0; k < samples.size() && constant; ++k) {
      const Emitter& e = ctx_.scene.emitters[samples[k].emitter];
      if (samples[k].valid && e.is_area() && ctx_.moves[e.mesh]) constant = false;
    }
    evaluate_where_constant(constant, v, view(occluders), [&](const auto& p, auto aux, auto tag) {
      using U = decltype(tag);
      // The light-border term needs each sample's rotation, and carries only a derivative: in T alone.
      const bool border = std::is_same_v<U, T> && !ctx_.borders.empty();
      Scratch<Rotation<U>> rotations(border ? n : 0, Rotation<U>::identity());
      light_samples<U>(p, in_scalar<U>(s.beta), in_scalar<U>(s.W), aux, view(dirs), samples, visible, depth,
                       out, border ? &rotations : nullptr);
      if constexpr (std::is_same_v<U, T>)
        if (border) border_(v, s.beta, rotations, out, rays);
    });
  }

 private:
  // The light samples of emitter_integral, each rotated to follow the occluders the others found, into
  // out's slots (U: T, or double where the integral is constant in θ).
  template <class U>
  void light_samples(const ShadingPoint<U>& at, const Vec3<U>& beta, const U& W,
                     std::span<const AuxHit<U>> occluders, std::span<const Vec3d> dirs,
                     const Scratch<EmitterSample<double>>& samples, const Scratch<char>& visible, int depth,
                     PathContributions<T>& out, Scratch<Rotation<U>>* rotations = nullptr) const {
    const SurfaceHit<U>& hit = at.hit;
    const ShadingFrame<U>& sf = at.sf;
    const Bsdf<U>& bsdf = at.bsdf;
    const int n = ctx_.opt.aux_rays;
    for (int k = 0; k < n; ++k) {
      const EmitterSample<double>& es = samples[k];
      // The light border's term needs every sample's rotation, the ones that missed the light too: it is the
      // rotation's, whatever this sample drew.
      if (!es.valid && !rotations) continue;
      // Leave-one-out: sample k is rotated by the occluders the other samples found (or, if none, the search
      // rays'), so its rotation does not depend on where it landed and E[∂W_k/∂θ] = 0 holds. Occluded samples
      // contribute nothing but keep their weight, which the other path's control variate needs.
      // Which point of what they found: the mean (the public implementation's), or the hit nearest the
      // silhouette (--grazing-light-occluder), whose motion the shadow's outline follows more closely.
      auto follow = [&](std::span<const AuxHit<U>> hits, std::span<const Vec3d> d, int skip) {
        return ctx_.opt.grazing_light_occluder ? most_grazing_occluder<U>(hits, d, skip)
                                               : mean_of_occluders<U>(hits, skip);
      };
      std::optional<Vec3<U>> p = follow(occluders.first(size_t(n)), dirs.first(size_t(n)), k);
      if (!p && occluders.size() > size_t(n))
        p = follow(occluders.subspan(size_t(n)), dirs.subspan(size_t(n)), -1);
      const Rotation<U> R = p ? rotation_following(hit.p, *p) : Rotation<U>::identity();
      if (rotations) (*rotations)[k] = R;
      if (!es.valid) continue;
      const Emitter& e = ctx_.scene.emitters[es.emitter];
      const Vec3<U> wi = R.apply(Vec3<U>(es.wi));
      // The integrand at the rotated direction: the emitter is re-intersected along it.
      Vec3<U> Le;
      U light_pdf;
      if (e.is_area()) {
        // A still light through its plane (fewer tape operations); in double (nothing recorded) as before.
        const SurfaceHit<U> y =
            ctx_.moves[e.mesh] || std::is_same_v<U, double>
                ? reintersect(ctx_.scene, ctx_.template state_of<U>(), e.mesh, es.triangle, hit.p, wi)
                : reintersect_still(ctx_.scene, ctx_.template state_of<U>(), ctx_.state0, e.mesh, es.triangle,
                                    hit.p, wi);
        U cos_light = -dot(y.ng, wi);
        if (!(value(cos_light) > 0) || !(value(y.t) > 0)) continue;
        Le = ctx_.template state_of<U>().emitters[es.emitter].radiance * falloff_profile(e, y.u, y.v);
        light_pdf = area_emitter_pdf(ctx_.scene, e, y, y.t * y.t, cos_light);
      } else {
        Le = environment_radiance(e, ctx_.template state_of<U>().emitters[es.emitter], wi);
        light_pdf = U(emitter_choice_probability(ctx_.scene)) * environment_pdf(e, wi);
      }
      Contribution<T>& c = out.light_sample(depth, k);
      // The weight p(Rω) / p(ω) (Eq. 15, 20), with p the light's density as seen from the shading point at θ₀
      // (the estimate f / p(ω, θ₀) is the same whichever p is split off). Seen from the moving point, the
      // light's solid angle moves, and the density, non-zero at its border, would then have E[∂W] ≠ 0 —
      // which the other path's control variate (Eq. 28) assumes away. Seen from the point at θ₀, W changes
      // only through the rotation: E[∂W] = 0 exactly where no occluder rotates the samples, and otherwise
      // only the flux of the density across the light's outline under the rotation's (small) velocity
      // remains.
      const U p_fixed = e.is_area() ? area_pdf_seen_from_theta0(e, es, value(hit.p), wi) : light_pdf;
      c.W = T(W * p_fixed / detach(p_fixed));
      if (!visible[k]) continue;
      const Vec3<U> wi_local = sf.frame.to_local(wi);
      const Vec3<U> f = bsdf.eval(sf.wo, wi_local);
      const U w_mis = power_heuristic(U(double(n)) * light_pdf, bsdf.pdf(sf.wo, wi_local));
      c.f = Vec3<T>(beta * f * Le * (w_mis / (U(double(n)) * p_fixed)));
    }
  }

  // The solid-angle density of sampling the emitter triangle that `es` chose, along direction w, from the
  // shading point x0 and the scene at θ₀: p = P(triangle) / area · t² / cos, with t and cos for the
  // triangle's plane (emitters are planar rectangles and disks), so that only w carries a derivative.
  template <class U>
  U area_pdf_seen_from_theta0(const Emitter& e, const EmitterSample<double>& es, const Vec3d& x0,
                              const Vec3<U>& w) const {
    const auto& P = ctx_.state0.positions[e.mesh];
    const auto& tri = ctx_.scene.meshes[e.mesh].triangles[es.triangle];
    const Vec3d c = cross(P[tri[1]] - P[tri[0]], P[tri[2]] - P[tri[0]]);
    const double area = 0.5 * length(c);
    const Vec3d n = c / (2 * area);
    const double d = dot(n, P[tri[0]] - x0);  // signed distance of the plane from x0
    const U cos_w = abs(dot(Vec3<U>(n), w));
    const double choice =
        emitter_choice_probability(ctx_.scene) * triangle_choice_probability(e, es.triangle);
    return U(choice * d * d / area) / (cos_w * cos_w * cos_w);
  }

  const ReparamContext<T>& ctx_;
  ConvolvedEmitterIntegral<T> convolved_;
  LightBorderTerm<T> border_;
};

}  // namespace vg
