#pragma once
// The path tracer of Loubet et al. 2019 (docs/design.md § reparam): every integral with small angular support
// (pixel filter, emitter solid angle, narrow BSDF lobe) is reparameterized by a rotation that follows the
// occluder found by auxiliary rays (§4.1, §4.3); large-support BSDF integrals are first convolved with a vMF
// kernel (§4.2, App. D); each sample is a pair of correlated paths combined with control variates
// (§5.3–5.4). Sampling decisions are all made at θ₀ (detached); only the rotations and the weights carry
// derivatives. One file per integral: pixel_integral.h, emitter_integral.h (with
// convolved_emitter_integral.h and light_border_term.h), bsdf_integral.h; what they share is
// reparam_context.h. This file is the path loop.
#include "estimators/reparam/bsdf_integral.h"
#include "estimators/reparam/emitter_integral.h"
#include "estimators/reparam/path_pair.h"
#include "estimators/reparam/pixel_integral.h"
#include "estimators/reparam/reparam_context.h"
#include "render/emitters.h"

namespace vg {

template <class T>
class ReparamTracer {
 public:
  /// state0 is the scene at θ₀ in double: detached sampling decisions need no derivatives and are made there.
  ReparamTracer(const Scene& scene, const SceneState<T>& state, const SceneState<double>& state0,
                const Accel& accel, const PixelFilter& filter, const ReparamOptions& options,
                const HemisphereCorrection& correction)
      : ctx_(scene, state, state0, accel, filter, options, correction),
        pixel_(ctx_),
        emitter_(ctx_),
        bsdf_(ctx_) {}

  /// One sample of pixel (px, py): a pair of paths sharing the numbers of `shared`, each with its own stream.
  Vec3<T> sample_pixel(int px, int py, uint64_t seed, uint64_t pixel, int sample, uint64_t& rays) const {
    const SampleRng shared(seed, pixel, sample, Stream::kPath);
    PathContributions<T> path[2] = {{ctx_.scene.render.max_depth, ctx_.opt.aux_rays},
                                    {ctx_.scene.render.max_depth, ctx_.opt.aux_rays}};
    for (int q = 0; q < 2; ++q) {
      const SampleRng own(seed, pixel, 2 * uint64_t(sample) + q, Stream::kPair);
      PathState<T> s;
      RayHit first;
      pixel_.sample(px, py, shared, own, s, first, rays);
      trace(s, first, shared, own, path[q], rays);
    }
    return combine_pair(path[0], path[1], ctx_.opt.control_variates);
  }

 private:
  // The path from its first segment on: at each vertex its emission, the emitter integral and the BSDF
  // integral, which chooses the next segment.
  void trace(PathState<T>& s, RayHit rh, const SampleRng& shared, const SampleRng& own,
             PathContributions<T>& out, uint64_t& rays) const {
    const Scene& scene = ctx_.scene;
    const int max_depth = scene.render.max_depth, n = ctx_.opt.aux_rays;
    for (int depth = 0;; ++depth) {
      // The slot's weight is the path's, whether or not it finds emission: the control variate of the other
      // path needs ∂W over every path that got here, or E[∂W] = 0 no longer holds for what it multiplies.
      out.emission(depth).W = s.W;
      if (!rh.hit()) {
        out.emission(depth).f +=
            s.beta * environment_radiance_mis(scene, ctx_.state, s.dir, depth > 0, s.prev_bsdf_pdf, n);
        out.end_at(depth, 0, s.W);
        return;
      }
      // A vertex on a still mesh, reached by a segment and throughput without derivatives, is constant in θ:
      // found, and its emission evaluated, in double. hit0 is the vertex at θ₀ either way, for the detached
      // sampling decisions.
      const bool constant = ctx_.only_geometry_moves && !ctx_.moves[rh.mesh] && !has_derivative(s.origin) &&
                            !has_derivative(s.dir) && !has_derivative(s.beta) &&
                            !has_derivative(s.prev_bsdf_pdf);
      SurfaceHit<double> hit0;
      SurfaceHit<T> hit;
      evaluate_in_double_where<T>(constant, [&](auto tag) {
        using U = decltype(tag);
        const SurfaceHit<U> at = reintersect(scene, ctx_.template state_of<U>(), rh.mesh, rh.triangle,
                                             in_scalar<U>(s.origin), in_scalar<U>(s.dir));
        if constexpr (std::is_same_v<U, double>) {
          hit0 = at, hit = lift_hit<T>(at);
        } else {
          hit = at;
          hit0.p = value(at.p), hit0.ng = value(at.ng), hit0.ns = value(at.ns);
          hit0.u = value(at.u), hit0.v = value(at.v);
        }
        out.emission(depth).f +=
            Vec3<T>(in_scalar<U>(s.beta) * area_emission_mis(scene, ctx_.template state_of<U>(), at,
                                                             -in_scalar<U>(s.dir), depth > 0,
                                                             in_scalar<U>(s.prev_bsdf_pdf), n));
      });
      const Mesh& mesh = scene.meshes[rh.mesh];
      const Vec3<T> wo_world = -s.dir;
      if (depth + 2 > max_depth || mesh.material < 0) {
        out.end_at(depth, 0, s.W);
        return;
      }
      const MaterialType type = scene.materials[mesh.material].type;
      const Bsdf<T> bsdf(type, ctx_.state.materials[mesh.material], hit.u, hit.v);
      // The same shading point at θ₀ in double, for the detached sampling.
      const Bsdf<double> bsdf0(type, ctx_.state0.materials[mesh.material], hit0.u, hit0.v);
      const Detached at0{bsdf0, hit0, shading_frame(bsdf0, hit0, value(wo_world)), value(wo_world)};
      const ShadingFrame<T> sf = constant ? lift_frame<T>(at0.sf) : shading_frame(bsdf, hit, wo_world);
      const Vertex<T> v{hit, sf, bsdf, wo_world, at0, shared, own, depth};
      emitter_(v, s, out, rays);
      if (!bsdf_(v, s, rh, rays)) {
        out.end_at(depth, n,
                   s.W);  // W includes the weight of the integral that ended the path, if it had one
        return;
      }
    }
  }

  ReparamContext<T> ctx_;
  PixelIntegral<T> pixel_;
  EmitterIntegral<T> emitter_;
  BsdfIntegral<T> bsdf_;
};

}  // namespace vg
