#pragma once
// The emitter integral convolved over the emitter's uv square (--emitter-convolution, emitter_kernel.h):
// each light sample a Gaussian offset about one outer point, so that its rotation follows the occluder
// outline near it.
#include <algorithm>
#include <cmath>
#include <optional>

#include "estimators/reparam/emitter_kernel.h"
#include "estimators/reparam/path_pair.h"
#include "estimators/reparam/reparam_context.h"
#include "render/emitters.h"

namespace vg {

template <class T>
class ConvolvedEmitterIntegral {
 public:
  explicit ConvolvedEmitterIntegral(const ReparamContext<T>& ctx) : ctx_(ctx) {}

  // The emitter integral convolved over the emitter's uv square (emitter_kernel.h): an outer point u_o,
  // uniform over the square and shared by the pair, and n inner samples uv' ~ k(· | u_o), each rotated to
  // follow the most grazing hit among the other samples' and the search rays'. With u_o uniform (density 1 in
  // uv), the estimate of inner sample ω̂ is f(Rω̂) k(uv(Rω̂)) / (C(uv(Rω̂)) · p(ω̂)), p = k · |duv/dω| its density
  // at θ₀; split as in emitter_integral into W = p(Rω̂) / p(ω̂) and f / (C |duv/dω|).
  void operator()(const Vertex<T>& v, const PathState<T>& s, PathContributions<T>& out,
                  uint64_t& rays) const {
    const SurfaceHit<T>& hit = v.hit;
    const ShadingFrame<T>& sf = v.sf;
    const Bsdf<T>& bsdf = v.bsdf;
    const Detached& at0 = v.at0;
    const SampleRng &shared = v.shared, &own = v.own;
    const int depth = v.depth;
    const Vec3<T>& beta = s.beta;
    const T& W = s.W;
    const int n = ctx_.opt.aux_rays;
    const int ne = int(ctx_.scene.emitters.size());
    const int index = std::min(ne - 1, int(shared.get(dims::bounce(depth, dims::kEmitterChoice)) * ne));
    const Emitter& e = ctx_.scene.emitters[index];
    const EmitterPlane& plane = ctx_.planes[index];
    const double uo = shared.get(dims::bounce(depth, dims::kEmitterPoint));
    const double vo = shared.get(dims::bounce(depth, dims::kEmitterPoint + 1));
    const Vec3d x0 = value(hit.p);
    // σ fixed per shading point (not per u_o, or C would not be the kernel's mass): the paper's κ as an
    // angle, at the emitter's centre.
    const UvKernel kernel(plane, length(plane.point(0.5, 0.5) - x0) / std::sqrt(ctx_.opt.kappa));
    const double choice = emitter_choice_probability(ctx_.scene);
    const int m = ctx_.opt.emitter_search_rays;
    // Slots 0 … n − 1 are the inner samples, n … n + m − 1 the search rays below; all traced as one batch.
    Scratch<Vec3d> dirs(n + m);
    Scratch<char> valid(n, 0), visible(n, 0);
    Scratch<AuxHit<T>> occluders(n + m);
    Scratch<AuxRay> batch;
    for (int k = 0; k < n; ++k) {
      const uint32_t d = reparam_dims::bounce(depth, reparam_dims::kLightSamples + 4 * k);
      double u, v;
      kernel.sample(uo, vo, own.get(d), own.get(d + 1), u, v);
      const Vec3d to = plane.point(u, v) - x0;
      const double dist = length(to);
      dirs[k] = to / dist;
      // Off the square the emitter sends nothing, but the ray still looks for occluders.
      if (!(-dot(plane.normal, dirs[k]) > kMinLightCosine) ||
          !geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, dirs[k]))
        continue;
      valid[k] = 1;
      if (const std::optional<Ray> r = shadow_ray_towards(hit, sf, dirs[k], dist)) batch.push_back({*r, k});
    }
    // Search rays: a ring of m shadow rays at 2σ around u_o (randomly turned), never left out. With only the
    // n − 1 other samples to find the occluder, a kernel whose edge the outline crosses finds it with
    // probability 1 − (1 − q)^(n−1), q the kernel mass it covers, and the rotation misses the outline's
    // motion otherwise: for a straight outline, a fraction E[Φ(T)^(n−1)] = 1/n of the boundary term is lost
    // (measured on shadow.json's scale: MAE_rel 0.31 / 0.16 / 0.085 for n = 2 / 4 / 8). The ring finds any
    // outline within about 2σ cos(π/m) of u_o; the rotation still does not depend on the sample it turns.
    const double turn = own.get(reparam_dims::bounce(depth, reparam_dims::kSearchTurn));
    for (int j = 0; j < m; ++j) {
      const double phi = 2 * M_PI * (j + turn) / m;
      const Vec3d to =
          plane.point(uo + 2 * kernel.su * std::cos(phi), vo + 2 * kernel.sv * std::sin(phi)) - x0;
      const double dist = length(to);
      dirs[n + j] = to / dist;
      if (!geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, dirs[n + j])) continue;
      if (const std::optional<Ray> r = shadow_ray_towards(hit, sf, dirs[n + j], dist))
        batch.push_back({*r, n + j});
    }
    Scratch<RayHit> hits(n + m);
    ctx_.trace_aux_rays(batch, occluders, hits, rays, ReparamContext<T>::AuxNormals::kValueOnly);
    for (const AuxRay& r : batch)
      if (r.slot < n) visible[r.slot] = !hits[r.slot].hit();
    // p(w) = P(emitter) k(uv(w) | u_o) |duv/dω|(w), seen from x0 at θ₀; only w carries a derivative.
    auto density = [&](const Vec3<T>& w, T& C, T& jacobian) {
      T u, v, t, cos;
      if (!plane.trace(x0, w, u, v, t, cos)) return T(0.0);
      C = kernel.mass_over_square(u, v);
      jacobian = t * t / (cos * T(plane.area));
      return T(choice) * kernel.density(u, v, uo, vo) * jacobian;
    };
    for (int k = 0; k < n; ++k) {
      if (!valid[k]) continue;
      // The most grazing hit but sample k's own, the one nearest the outline whose motion the rotation must
      // follow (translate.x on shadow.json at 2048 spp: 0.044, against 0.059 following the mean of the hits).
      const auto p = most_grazing_occluder<T>(view(occluders), view(dirs), k);
      const Rotation<T> R = p ? rotation_following(hit.p, *p) : Rotation<T>::identity();
      const Vec3<T> wi = R.apply(Vec3<T>(dirs[k]));
      T C0, J0, C, J;
      const T p0 = density(Vec3<T>(dirs[k]), C0, J0);
      if (!(value(p0) > 0)) continue;
      const T p_fixed = density(wi, C, J);
      Contribution<T>& c = out.light_sample(depth, k);
      c.W = W * p_fixed / detach(p0);
      if (!visible[k]) continue;
      // The integrand at the rotated direction, in T: the emitter's plane re-intersected along it (its uv
      // extends affinely past the triangle, and the profile is zero off the square).
      SurfaceHit<T> y = reintersect(ctx_.scene, ctx_.state, e.mesh, 0, hit.p, wi);
      const T cos_light = -dot(y.ng, wi);
      if (!(value(cos_light) > 0) || !(value(y.t) > 0)) continue;
      if (!(value(y.u) > 0 && value(y.u) < 1 && value(y.v) > 0 && value(y.v) < 1)) continue;
      const Vec3<T> Le = ctx_.state.emitters[index].radiance * falloff_profile(e, y.u, y.v);
      const T light_pdf = area_emitter_pdf(ctx_.scene, e, y, y.t * y.t, cos_light);
      const Vec3<T> wi_local = sf.frame.to_local(wi);
      const T w_mis = power_heuristic(T(double(n)) * light_pdf, bsdf.pdf(sf.wo, wi_local));
      c.f = beta * bsdf.eval(sf.wo, wi_local) * Le * (w_mis / (T(double(n) * choice) * C * J));
    }
  }

 private:
  const ReparamContext<T>& ctx_;
};

}  // namespace vg
