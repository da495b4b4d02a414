#pragma once
// The three materials the experiments need: diffuse, roughconductor, roughdielectric (Walter et al. 2007),
// the rough ones with a GGX or Beckmann microfacet distribution (microfacet.h). All in the local shading
// frame (normal +z), templated on T. Diffuse and conductor are two-sided (the caller flips the frame towards
// wo); the dielectric uses the frame of the outward geometric normal.
#include <stdexcept>

#include "render/albedo_texture.h"
#include "render/microfacet.h"
#include "scene/scene_state.h"

namespace vg {

template <class T>
struct BsdfSample {
  Vec3<T> wi;
  Vec3<T> weight;  ///< f · |cos θi| / pdf
  T pdf{0.0};      ///< per solid angle
  bool valid = false;
};

template <class T>
class Bsdf {
 public:
  /// The material at a surface point of texture coordinates (u, v) (SurfaceHit::u, v): a textured diffuse
  /// albedo is looked up there.
  Bsdf(MaterialType type, const MaterialState<T>& m, const T& u, const T& v)
      : type_(type), m_(m), albedo_(type == MaterialType::kDiffuse ? albedo_at(m, u, v) : m.albedo) {}
  /// An untextured material (tests, and materials known to have no texture).
  Bsdf(MaterialType type, const MaterialState<T>& m) : type_(type), m_(m), albedo_(m.albedo) {
    if (!m.texels.empty()) throw std::logic_error("Bsdf: a textured material needs the hit's uv");
  }

  MaterialType type() const { return type_; }
  /// Whether the material transmits (then its frame must not be flipped).
  bool two_sided() const { return type_ != MaterialType::kRoughDielectric; }

  /// f(wo, wi) · |cos θi|.
  Vec3<T> eval(const Vec3<T>& wo, const Vec3<T>& wi) const {
    switch (type_) {
      case MaterialType::kDiffuse:
        // Lambertian reflection does not depend on wo, and wo is not checked against the shading normal: on a
        // coarse smooth-shaded mesh the interpolated normal turns away from the viewer in a thin band inside
        // every silhouette, and a wo.z <= 0 test made that band black, a discontinuity on no mesh edge,
        // which edge sampling cannot see (it read 0.65 of fd's gradient on fig3_shadow's scale and 1.32 on a
        // 320-triangle sphere against the sky). Which side of the surface wo is on is the geometric normal's
        // business (shading_frame, geometry_allows).
        if (value(wi.z) <= 0) return Vec3<T>();
        return albedo_ * (wi.z * T(kInvPi));
      case MaterialType::kRoughConductor: {
        if (value(wo.z) <= 0 || value(wi.z) <= 0) return Vec3<T>();
        Vec3<T> h = normalize(wo + wi);
        const Microfacet<T> mf = microfacet();
        T d = mf.D(h), g = mf.G2(wo, wi);
        return fresnel_schlick(m_.specular, dot(wo, h)) * (d * g / (T(4.0) * wo.z));
      }
      case MaterialType::kRoughDielectric:
        return dielectric_eval(wo, wi);
    }
    return Vec3<T>();
  }

  /// pdf of sample() per solid angle.
  T pdf(const Vec3<T>& wo, const Vec3<T>& wi) const {
    switch (type_) {
      case MaterialType::kDiffuse:  // whatever wo (see eval)
        return pdf_cosine_hemisphere_local(wi);
      case MaterialType::kRoughConductor: {
        if (value(wo.z) <= 0 || value(wi.z) <= 0) return T(0.0);
        Vec3<T> h = normalize(wo + wi);
        return microfacet().pdf(wo, h) / (T(4.0) * dot(wo, h));
      }
      case MaterialType::kRoughDielectric:
        return dielectric_pdf(wo, wi);
    }
    return T(0.0);
  }

  /// Samples wi given wo; u_lobe chooses reflection or transmission for the dielectric.
  BsdfSample<T> sample(const Vec3<T>& wo, double u_lobe, double u1, double u2) const {
    BsdfSample<T> s;
    switch (type_) {
      case MaterialType::kDiffuse: {  // whatever wo (see eval)
        double a = 2 * u1 - 1, b = 2 * u2 - 1, r, phi;
        if (a == 0 && b == 0) return s;
        if (std::abs(a) > std::abs(b))
          r = a, phi = (kPi / 4) * (b / a);
        else
          r = b, phi = kPi / 2 - (kPi / 4) * (a / b);
        double x = r * std::cos(phi), y = r * std::sin(phi);
        s.wi = Vec3<T>(T(x), T(y), T(std::sqrt(std::max(0.0, 1 - x * x - y * y))));
        break;
      }
      case MaterialType::kRoughConductor: {
        if (value(wo.z) <= 0) return s;
        Vec3<T> m;
        if (!microfacet().sample(wo, u1, u2, m)) return s;
        s.wi = reflect(wo, m);
        if (value(s.wi.z) <= 0) return s;
        break;
      }
      case MaterialType::kRoughDielectric: {
        Vec3<T> wo_up = value(wo.z) < 0 ? -wo : wo;
        Vec3<T> m;
        if (!microfacet().sample(wo_up, u1, u2, m)) return s;
        // Lobe choice by Fresnel at θ₀ (paper App. A: a detached decision; pdf() uses the same probability).
        double f = value(fresnel_dielectric(dot(wo, m), m_.ior));
        if (u_lobe < f) {
          s.wi = reflect(wo, m);
          if (value(s.wi.z * wo.z) <= 0) return s;
        } else {
          T etap;
          if (!refract(wo, m, m_.ior, s.wi, etap)) return s;
          if (value(s.wi.z * wo.z) >= 0) return s;
        }
        break;
      }
    }
    s.pdf = pdf(wo, s.wi);
    if (!(value(s.pdf) > 0)) return s;
    s.weight = eval(wo, s.wi) / s.pdf;
    s.valid = true;
    return s;
  }

 private:
  Microfacet<T> microfacet() const { return {m_.distribution, m_.roughness}; }

  static T pdf_cosine_hemisphere_local(const Vec3<T>& w) { return value(w.z) > 0 ? w.z * T(kInvPi) : T(0.0); }

  // Half vector of a dielectric pair, oriented to +z; returns false for configurations with no density.
  bool dielectric_half(const Vec3<T>& wo, const Vec3<T>& wi, Vec3<T>& m, T& etap, bool& reflection) const {
    T co = wo.z, ci = wi.z;
    if (value(co) == 0 || value(ci) == 0) return false;
    reflection = value(co * ci) > 0;
    etap = T(1.0);
    if (!reflection) etap = value(co) > 0 ? m_.ior : T(1.0) / m_.ior;
    m = wi * etap + wo;
    if (value(length_squared(m)) == 0) return false;
    m = normalize(m);
    if (value(m.z) < 0) m = -m;
    // Discard back-facing microfacets.
    if (value(dot(m, wi) * ci) < 0 || value(dot(m, wo) * co) < 0) return false;
    return true;
  }

  Vec3<T> dielectric_eval(const Vec3<T>& wo, const Vec3<T>& wi) const {
    Vec3<T> m;
    T etap;
    bool reflection;
    if (!dielectric_half(wo, wi, m, etap, reflection)) return Vec3<T>();
    const Microfacet<T> mf = microfacet();
    T F = fresnel_dielectric(dot(wo, m), m_.ior);
    Vec3<T> wo_up = value(wo.z) < 0 ? -wo : wo, wi_up = value(wi.z) < 0 ? -wi : wi;
    T G = mf.G2(wo_up, wi_up), D = mf.D(m);
    if (reflection) return Vec3<T>(D * G * F / abs(T(4.0) * wo.z));
    T denom = sqr(dot(wi, m) + dot(wo, m) / etap) * wi.z * wo.z;
    T ft = D * (T(1.0) - F) * G * abs(dot(wi, m) * dot(wo, m) / denom);
    ft = ft / (etap * etap);  // radiance is compressed by the squared ratio of indices
    return Vec3<T>(ft * abs(wi.z));
  }

  T dielectric_pdf(const Vec3<T>& wo, const Vec3<T>& wi) const {
    Vec3<T> m;
    T etap;
    bool reflection;
    if (!dielectric_half(wo, wi, m, etap, reflection)) return T(0.0);
    double f = value(fresnel_dielectric(dot(wo, m), m_.ior));
    Vec3<T> wo_up = value(wo.z) < 0 ? -wo : wo;
    T dv = microfacet().pdf(wo_up, m);  // normals are sampled for the upper-side wo
    if (reflection) return dv / (T(4.0) * abs(dot(wo, m))) * T(f);
    T dm_dwi = abs(dot(wi, m)) / sqr(dot(wi, m) + dot(wo, m) / etap);
    return dv * dm_dwi * T(1.0 - f);
  }

  MaterialType type_;
  const MaterialState<T>& m_;
  Vec3<T> albedo_;  ///< diffuse: at the shading point
};

}  // namespace vg
