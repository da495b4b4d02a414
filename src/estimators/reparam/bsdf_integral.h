#pragma once
// The BSDF integral of reparam (paper §4.2–4.3, App. D): a small-support lobe is sampled n times and its
// sample 0 rotated to follow the occluder the others found; a large-support one (diffuse, or rougher than
// --roughness-threshold) is first convolved with a vMF kernel about an outer direction sampled at θ₀, its
// inner sample rotated and divided by the hemisphere correction. Sample 0 continues the path.
#include <optional>

#include "estimators/reparam/reparam_context.h"
#include "render/warps.h"

namespace vg {

template <class T>
class BsdfIntegral {
 public:
  explicit BsdfIntegral(const ReparamContext<T>& ctx) : ctx_(ctx) {}

  // Samples the next direction; returns false when the path ends.
  bool operator()(const Vertex<T>& v, PathState<T>& s, RayHit& next, uint64_t& rays) const {
    const SurfaceHit<T>& hit = v.hit;
    const ShadingFrame<T>& sf = v.sf;
    const Bsdf<T>& bsdf = v.bsdf;
    const Detached& at0 = v.at0;
    const Vec3<T>& wo_world = v.wo_world;
    const SampleRng &shared = v.shared, &own = v.own;
    const int depth = v.depth;
    const int n = ctx_.opt.aux_rays;
    const Material& mat = ctx_.scene.materials[ctx_.scene.meshes[hit.mesh].material];
    const bool convolve = ctx_.opt.convolution && (mat.type == MaterialType::kDiffuse ||
                                                   mat.roughness > ctx_.opt.roughness_threshold);
    auto own_dim = [&](int k, int i) {
      return own.get(reparam_dims::bounce(depth, reparam_dims::kBsdfSamples + 3 * k + i));
    };
    Scratch<AuxHit<T>> aux(n);
    Scratch<AuxRay> batch;
    Scratch<RayHit> hits(n);
    if (!convolve) {
      // Small support: n samples of the lobe itself; sample 0 continues the path.
      Vec3d dir0;
      for (int k = 0; k < n; ++k) {
        BsdfSample<double> bs = at0.bsdf.sample(at0.sf.wo, own_dim(k, 0), own_dim(k, 1), own_dim(k, 2));
        if (!bs.valid) {
          if (k == 0) return false;
          continue;
        }
        const Vec3d w = at0.sf.frame.to_world(bs.wi);
        if (!geometry_allows(at0.bsdf, at0.sf.ng, at0.wo_world, w)) {
          if (k == 0) return false;
          continue;
        }
        batch.push_back({Ray{value(sf.origin_towards(hit.p, Vec3<T>(w))), w}, k});
        if (k == 0) dir0 = w;
      }
      ctx_.trace_aux_rays(batch, aux, hits, rays);
      next = hits[0];
      return step_path([&](const auto& hit, const auto& sf, const auto& bsdf, const auto& wo_world, auto aux,
                           auto& step) { return continue_in_lobe(hit, sf, bsdf, wo_world, aux, dir0, step); },
                       v, aux, hits, s);
    }
    // Large support (Eq. 18, App. D): outer direction ω by the BSDF's own sampling at θ₀ (shared by the
    // pair), inner direction μ ~ vMF(κ) around it (own), μ reparameterized; weight f(Rμ) k(Rμ, ω) / (C p(ω)
    // k(μ, ω)). ω and the hemisphere of C are detached: ∫_H0 dω ∫ f(μ, θ) k(μ, ω) / C_H0(μ) dμ is the
    // integral for every θ, so the outer sample need not move. Moving it with the shading frame (a point
    // sliding under a fixed ray, a rotating normal) puts κ · (μ − ω) · ∂ω into ∂k, noise the pair's control
    // variate cancels only where both paths see the same thing.
    const BsdfSample<double> outer =
        at0.bsdf.sample(at0.sf.wo, shared.get(dims::bounce(depth, dims::kBsdfLobe)),
                        shared.get(dims::bounce(depth, dims::kBsdfDirection)),
                        shared.get(dims::bounce(depth, dims::kBsdfDirection + 1)));
    if (!outer.valid) return false;
    const Vec3d omega = at0.sf.frame.to_world(outer.wi);
    const Frame<double> kernel_frame(omega);
    Vec3d mu0;
    for (int k = 0; k < n; ++k) {
      const Vec3d mu = kernel_frame.to_world(sample_vmf(ctx_.opt.kappa, own_dim(k, 0), own_dim(k, 1)));
      if (k == 0) mu0 = mu;
      if (!geometry_allows(bsdf, sf.ng, wo_world, Vec3<T>(mu))) continue;  // no surface behind: no hit to use
      batch.push_back({Ray{value(sf.origin_towards(hit.p, Vec3<T>(mu))), mu}, k});
    }
    ctx_.trace_aux_rays(batch, aux, hits, rays);
    // μ0 below the surface traces nothing: the path ends there (below, whatever the rotation does to it).
    const bool traced0 = !batch.empty() && batch[0].slot == 0;
    next = hits[0];
    const Kernel kernel{omega, at0.sf.frame.n, mu0, outer.pdf, traced0};
    return step_path(
        [&](const auto& hit, const auto& sf, const auto& bsdf, const auto& wo_world, auto aux, auto& step) {
          return continue_in_kernel(hit, sf, bsdf, wo_world, aux, kernel, step);
        },
        v, aux, hits, s);
  }

 private:
  // What a BSDF integral reads and updates of its path: throughput and weight in; throughput, weight, the
  // next segment and the BSDF density for the next vertex's MIS out.
  template <class U>
  struct Step {
    Vec3<U> beta;
    U W;
    U prev_bsdf_pdf{0.0};
    Vec3<U> origin, dir;
  };

  // Runs eval (continue_in_lobe or continue_in_kernel) in double when the integral is constant in θ (a
  // constant vertex whose auxiliary rays met only still meshes), else in T, and writes the step back.
  template <class Eval>
  bool step_path(const Eval& eval, const Vertex<T>& v, const Scratch<AuxHit<T>>& aux,
                 const Scratch<RayHit>& hits, PathState<T>& s) const {
    // The step in U written back to the path (T of a double is the value without derivatives).
    auto write_back = [&](bool go, const auto& step) {
      s.beta = Vec3<T>(step.beta), s.W = T(step.W);
      if (go)
        s.prev_bsdf_pdf = T(step.prev_bsdf_pdf), s.origin = Vec3<T>(step.origin), s.dir = Vec3<T>(step.dir);
      return go;
    };
    const bool constant = ctx_.constant_vertex(v.hit, v.sf, s.beta, s.W) && ctx_.found_only_still(hits);
    return evaluate_where_constant(constant, v, view(aux), [&](const auto& at, auto aux_u, auto tag) {
      using U = decltype(tag);
      Step<U> step;
      step.beta = in_scalar<U>(s.beta), step.W = in_scalar<U>(s.W);
      return write_back(eval(at.hit, at.sf, at.bsdf, at.wo_world, aux_u, step), step);
    });
  }

  // Small support: the lobe sample dir0 rotated to follow the occluder the other samples found.
  template <class U>
  bool continue_in_lobe(const SurfaceHit<U>& hit, const ShadingFrame<U>& sf, const Bsdf<U>& bsdf,
                        const Vec3<U>& wo_world, std::span<const AuxHit<U>> aux, const Vec3d& dir0,
                        Step<U>& s) const {
    const Vec3<U> wi = rotation_of_sample0(hit.p, aux).apply(Vec3<U>(dir0));
    const Vec3<U> wi_local = sf.frame.to_local(wi);
    const U pdf = bsdf.pdf(sf.wo, wi_local);
    if (!(value(pdf) > 0)) return false;
    s.W *= pdf / detach(pdf);
    if (!geometry_allows(bsdf, sf.ng, wo_world, wi)) return false;
    s.beta *= bsdf.eval(sf.wo, wi_local) / pdf;
    s.prev_bsdf_pdf = pdf;
    s.origin = sf.origin_towards(hit.p, wi);
    s.dir = wi;
    return true;
  }

  // The convolved integral's detached pieces: outer direction ω, the shading normal at θ₀, the inner sample
  // μ0 that continues the path, the outer sample's density, and whether μ0 was above the surface.
  struct Kernel {
    Vec3d omega, normal0, mu0;
    double outer_pdf;
    bool traced0;
  };

  // Large support: μ0 rotated, weighted by the vMF kernel's ratio k(Rμ, ω) / k(μ, ω) and divided by C.
  template <class U>
  bool continue_in_kernel(const SurfaceHit<U>& hit, const ShadingFrame<U>& sf, const Bsdf<U>& bsdf,
                          const Vec3<U>& wo_world, std::span<const AuxHit<U>> aux, const Kernel& k,
                          Step<U>& s) const {
    const Vec3<U> wi = rotation_of_sample0(hit.p, aux).apply(Vec3<U>(k.mu0));
    const Vec3<U> wi_local = sf.frame.to_local(wi);
    const U kernel = pdf_vmf(ctx_.opt.kappa, dot(wi, Vec3<U>(k.omega)));
    const double kernel0 = pdf_vmf(ctx_.opt.kappa, dot(k.mu0, k.omega));
    s.W *= kernel / U(kernel0);
    if (!k.traced0 || !geometry_allows(bsdf, sf.ng, wo_world, wi)) return false;  // the kernel spilled below
    const U C = ctx_.correction(dot(wi, Vec3<U>(k.normal0)));
    s.beta *= bsdf.eval(sf.wo, wi_local) / (C * k.outer_pdf);
    // MIS falls back to the BSDF's own density, as the paper does (§6): consistent on both strategies.
    s.prev_bsdf_pdf = bsdf.pdf(sf.wo, wi_local);
    s.origin = sf.origin_towards(hit.p, wi);
    s.dir = wi;
    return true;
  }

  const ReparamContext<T>& ctx_;
};

}  // namespace vg
