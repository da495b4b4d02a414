#pragma once
// Emitters in T: the radiance they send, and next-event sampling with its pdf per solid angle. Which emitter
// and which triangle is sampled are discrete choices made at θ₀ (detached probabilities, paper App. A): the
// estimator stays unbiased for every θ because the choice does not depend on θ.
#include <algorithm>
#include <limits>

#include "core/rng.h"
#include "render/warps.h"
#include "scene/reintersect.h"

namespace vg {

template <class T>
inline T power_heuristic(const T& a, const T& b) {
  T a2 = a * a, b2 = b * b, sum = a2 + b2;
  // Both pdfs can underflow (a vMF lobe far from its axis squared): the sample then carries nothing.
  return value(sum) > 0 ? a2 / sum : T(0.0);
}

/// C¹ fall-off from 0 (x <= 0) to 1 (x >= 1).
template <class T>
T smooth_step(const T& x) {
  if (value(x) <= 0) return T(0.0);
  if (value(x) >= 1) return T(1.0);
  return x * x * (T(3.0) - T(2.0) * x);
}

/// The smooth_area profile at uv: 1 inside, falling smoothly to 0 over the border band (paper §6).
template <class T>
T falloff_profile(const Emitter& e, const T& u, const T& v) {
  const T inv_band = T(1.0 / e.band);
  switch (e.falloff) {
    case Falloff::kNone:
      return T(1.0);
    case Falloff::kSquare:
      return smooth_step(u * inv_band) * smooth_step((T(1.0) - u) * inv_band) * smooth_step(v * inv_band) *
             smooth_step((T(1.0) - v) * inv_band);
    case Falloff::kDisk:
      return smooth_step((T(1.0) - u) * inv_band);
  }
  return T(1.0);
}

/// Radiance leaving an emissive surface point towards w (unit, pointing away from the surface). One-sided:
/// the front is the side of the geometric normal.
template <class T>
Vec3<T> area_radiance(const Emitter& e, const EmitterState<T>& s, const SurfaceHit<T>& hit,
                      const Vec3<T>& w) {
  if (value(dot(hit.ng, w)) <= 0) return Vec3<T>();
  return s.radiance * falloff_profile(e, hit.u, hit.v);
}

/// Radiance arriving from the environment emitter e along direction w (pointing away from the scene).
template <class T>
Vec3<T> environment_radiance(const Emitter& e, const EmitterState<T>& s, const Vec3<T>& w) {
  if (e.type == EmitterType::kConstant) return s.radiance;
  // vmf_directional: irradiance-normalised vMF profile, L(w) = E · vMF(w; direction, κ).
  return s.radiance * pdf_vmf(e.kappa, dot(w, Vec3<T>(e.direction)));
}

/// pdf per solid angle of next-event sampling of environment emitter e in direction w (without the choice).
template <class T>
T environment_pdf(const Emitter& e, const Vec3<T>& w) {
  if (e.type == EmitterType::kConstant) return T(kUniformSpherePdf);
  return pdf_vmf(e.kappa, dot(w, Vec3<T>(e.direction)));
}

/// Probability (at θ₀) that next-event estimation picks a given emitter.
inline double emitter_choice_probability(const Scene& scene) { return 1.0 / double(scene.emitters.size()); }

/// Radiance from every environment emitter along dir, each weighted against BSDF sampling (pdf bsdf_pdf) by
/// the power heuristic when mis is set; light_samples is how many next-event samples each vertex takes.
template <class T>
Vec3<T> environment_radiance_mis(const Scene& scene, const SceneState<T>& state, const Vec3<T>& dir, bool mis,
                                 const T& bsdf_pdf, int light_samples) {
  Vec3<T> L;
  for (size_t i = 0; i < scene.emitters.size(); ++i) {
    const Emitter& e = scene.emitters[i];
    if (!e.is_environment()) continue;
    T w(1.0);
    if (mis)
      w = power_heuristic(bsdf_pdf,
                          T(light_samples * emitter_choice_probability(scene)) * environment_pdf(e, dir));
    L += environment_radiance(e, state.emitters[i], dir) * w;
  }
  return L;
}

/// Probability (at θ₀) of picking triangle tri of an area emitter.
inline double triangle_choice_probability(const Emitter& e, int tri) {
  return e.triangle_cdf[tri] - (tri > 0 ? e.triangle_cdf[tri - 1] : 0.0);
}

/// pdf per solid angle that next-event estimation from the origin of a ray reaches `hit` on area emitter e,
/// given the squared distance; includes the emitter choice.
template <class T>
T area_emitter_pdf(const Scene& scene, const Emitter& e, const SurfaceHit<T>& hit, const T& dist2,
                   const T& cos_light) {
  double choice = emitter_choice_probability(scene) * triangle_choice_probability(e, hit.triangle);
  return T(choice) / hit.area * dist2 / cos_light;
}

/// Radiance emitted by the surface at `hit` towards wo (unit, away from it), weighted against next-event
/// estimation (light_samples samples per vertex) by the power heuristic when mis is set; zero off emitters.
template <class T>
Vec3<T> area_emission_mis(const Scene& scene, const SceneState<T>& state, const SurfaceHit<T>& hit,
                          const Vec3<T>& wo, bool mis, const T& bsdf_pdf, int light_samples) {
  const int index = scene.meshes[hit.mesh].emitter;
  if (index < 0) return Vec3<T>();
  const Emitter& e = scene.emitters[index];
  const Vec3<T> Le = area_radiance(e, state.emitters[index], hit, wo);
  if (!mis || !(value(max_component(Le)) > 0)) return Le;
  const T light_pdf = area_emitter_pdf(scene, e, hit, hit.t * hit.t, abs(dot(hit.ng, wo)));
  return Le * power_heuristic(bsdf_pdf, T(double(light_samples)) * light_pdf);
}

template <class T>
struct EmitterSample {
  Vec3<T> wi;        ///< unit direction from the shading point towards the emitter
  T distance{0.0};   ///< infinity for environment emitters
  Vec3<T> radiance;  ///< arriving radiance (point lights: intensity / distance²)
  T pdf{0.0};        ///< per solid angle, including the emitter choice; for point lights the choice alone
  bool delta = false;
  bool valid = false;
  int emitter = -1;   ///< which emitter was chosen
  int triangle = -1;  ///< area emitters: which triangle
};

/// Light leaving an emitter closer to grazing than this counts as none. It carries nothing measurable, and
/// below it the cosine's sign is rounding: an emissive object that reflects, sampling its own triangle from a
/// point of it, saw a cosine of 1e-17, and reparam's density of that sample, ∝ (plane distance)² / cos³,
/// was 0 / 0 (a non-finite sample).
constexpr double kMinLightCosine = 1e-9;

/// Next-event estimation from x, reading random dimensions dim_base + kEmitterChoice … kEmitterTriangle.
template <class T>
EmitterSample<T> sample_emitter(const Scene& scene, const SceneState<T>& state, const Vec3<T>& x,
                                const SampleRng& rng, uint32_t dim_base) {
  EmitterSample<T> s;
  const int n = int(scene.emitters.size());
  const int index = std::min(n - 1, int(rng.get(dim_base + dims::kEmitterChoice) * n));
  s.emitter = index;
  const Emitter& e = scene.emitters[index];
  const EmitterState<T>& es = state.emitters[index];
  const double choice = emitter_choice_probability(scene);
  const double u1 = rng.get(dim_base + dims::kEmitterPoint);
  const double u2 = rng.get(dim_base + dims::kEmitterPoint + 1);
  switch (e.type) {
    case EmitterType::kSmoothArea:
    case EmitterType::kArea: {
      double ut = rng.get(dim_base + dims::kEmitterTriangle);
      int tri =
          int(std::lower_bound(e.triangle_cdf.begin(), e.triangle_cdf.end(), ut) - e.triangle_cdf.begin());
      tri = std::min(tri, int(e.triangle_cdf.size()) - 1);
      s.triangle = tri;
      Vec2d b = sample_uniform_triangle(u1, u2);
      SurfaceHit<T> y = surface_point(scene, state, e.mesh, tri, T(b.x), T(b.y));
      Vec3<T> d = y.p - x;
      T dist2 = dot(d, d);
      s.distance = sqrt(dist2);
      s.wi = d / s.distance;
      T cos_light = -dot(y.ng, s.wi);
      if (!(value(cos_light) > kMinLightCosine) || !(value(dist2) > 0)) return s;
      s.radiance = es.radiance * falloff_profile(e, y.u, y.v);
      s.pdf = area_emitter_pdf(scene, e, y, dist2, cos_light);
      break;
    }
    case EmitterType::kConstant: {
      s.wi = Vec3<T>(sample_uniform_sphere(u1, u2));
      s.distance = T(std::numeric_limits<double>::infinity());
      s.radiance = es.radiance;
      s.pdf = T(choice * kUniformSpherePdf);
      break;
    }
    case EmitterType::kVmfDirectional: {
      Frame<double> frame(e.direction);
      s.wi = Vec3<T>(frame.to_world(sample_vmf(e.kappa, u1, u2)));
      s.distance = T(std::numeric_limits<double>::infinity());
      s.radiance = environment_radiance(e, es, s.wi);
      s.pdf = T(choice) * environment_pdf(e, s.wi);
      break;
    }
    case EmitterType::kPoint: {
      Vec3<T> d = es.position - x;
      T dist2 = dot(d, d);
      s.distance = sqrt(dist2);
      s.wi = d / s.distance;
      s.radiance = es.radiance / dist2;
      s.pdf = T(choice);
      s.delta = true;
      break;
    }
  }
  s.valid = value(s.pdf) > 0;
  return s;
}

}  // namespace vg
