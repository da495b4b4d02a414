#pragma once
// The light-border term of reparam's emitter integral: the outline of a uniform area light, which rotated
// light samples cross (the emission jumps from L to 0 there, a discontinuity the paper's §6 sets aside by
// assuming emitters that fade to zero), edge sampled as seen from the shading point (light_border.h).
#include <algorithm>
#include <optional>

#include "estimators/reparam/path_pair.h"
#include "estimators/reparam/reparam_context.h"
#include "render/emitters.h"

namespace vg {

template <class T>
class LightBorderTerm {
 public:
  explicit LightBorderTerm(const ReparamContext<T>& ctx) : ctx_(ctx) {}

  // The term of the uniform area lights' own outlines that the rotated light samples cross (light_border.h):
  // ∮ g(ω) (∂ω_y − (1/n) Σ_k ∂R_k ω) · ν dℓ over the outline of one such light (chosen uniformly), at one
  // point of it uniform in arc length, with a shadow ray for its visibility at θ₀; g is the light
  // strategy's integrand f · Le · w_mis. A term of the derivative alone.
  void operator()(const Vertex<T>& v, const Vec3<T>& beta, const Scratch<Rotation<T>>& rotations,
                  PathContributions<T>& out, uint64_t& rays) const {
    const SurfaceHit<T>& hit = v.hit;
    const ShadingFrame<T>& sf = v.sf;
    const Bsdf<T>& bsdf = v.bsdf;
    const SampleRng& own = v.own;
    const int depth = v.depth;
    const int m = int(ctx_.borders.size());
    const uint32_t d = reparam_dims::bounce(depth, reparam_dims::kLightBorder);
    const LightOutline& b = ctx_.borders[std::min(m - 1, int(own.get(d) * m))];
    const Emitter& e = ctx_.scene.emitters[b.emitter];
    // Zero where nothing moves: no rotation (nothing occluded the other samples: most lit points), a still
    // shading point and a still light.
    if (!has_derivative(hit.p) && !ctx_.moves[e.mesh] &&
        std::none_of(rotations.begin(), rotations.end(), [](const Rotation<T>& R) {
          return has_derivative(R.row[0]) || has_derivative(R.row[1]) || has_derivative(R.row[2]);
        }))
      return;
    const Vec3d x = value(hit.p);
    const std::optional<LightBorder::Sample> s = b.outline.sample(x, own.get(d + 1), own.get(d + 2));
    if (!s) return;
    const double cos_light = -dot(s->face_normal, s->w);
    if (!(cos_light > kMinLightCosine) ||
        !geometry_allows(bsdf, sf.ng, sf.frame.to_world(sf.wo), Vec3<T>(s->w)))
      return;
    const Vec3<T> wi_local = sf.frame.to_local(Vec3<T>(s->w));
    const Vec3d f = value(bsdf.eval(sf.wo, wi_local));
    if (!(max_component(f) > 0)) return;
    const std::optional<Ray> r = shadow_ray_towards(hit, sf, s->w, s->distance);
    if (!r) return;
    ++rays;
    if (ctx_.accel.occluded(r->o, r->d, r->tmin, r->tmax)) return;
    const int n = ctx_.opt.aux_rays;
    // MIS as the light samples have it: n samples of this density against the BSDF's.
    // (Triangles are chosen by area: P(triangle) / its area is 1 / the light's area.)
    const double light_pdf =
        emitter_choice_probability(ctx_.scene) / e.total_area * s->distance * s->distance / cos_light;
    const double w_mis = value(power_heuristic(T(n * light_pdf), bsdf.pdf(sf.wo, wi_local)));
    const Vec3d g = f * value(ctx_.state.emitters[b.emitter].radiance) * w_mis;
    // (∂ω_y − (1/n) Σ_k ∂R_k ω) · ν, as a T whose value is zero.
    const Vec3<T> nu(s->nu);
    const auto& Q = ctx_.state.positions[e.mesh];
    const T outline = dot(normalize(Q[s->a] * T(1 - s->t) + Q[s->b] * T(s->t) - hit.p), nu);
    T velocity = outline - detach(outline);
    for (const Rotation<T>& R : rotations) {
      const T along = dot(R.apply(Vec3<T>(s->w)), nu);
      velocity -= (along - detach(along)) * T(1.0 / n);
    }
    out.add_derivative(Vec3<T>(value(beta) * g * (double(m) / s->pdf)) * velocity);
  }

 private:
  const ReparamContext<T>& ctx_;
};

}  // namespace vg
