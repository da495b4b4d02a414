#pragma once
// Microfacet normal distributions in the local frame (normal +z), isotropic α: GGX (Trowbridge–Reitz), with
// visible-normal sampling (Heitz 2018), and Beckmann, with sampling of D(m) cos θm. Microfacet<T> is the one
// interface the BSDFs use, the distribution chosen per material. Templated so that α and the directions carry
// derivatives.
#include <algorithm>
#include <cmath>

#include "core/frame.h"
#include "scene/scene.h"

namespace vg {

namespace microfacet_detail {
template <class T>
T max_zero(const T& x) {
  return value(x) > 0 ? x : T(0.0);
}
}  // namespace microfacet_detail

template <class T>
struct Ggx {
  T alpha;

  /// Normal distribution D(m), per unit solid angle of m (projected area normalised: ∫ D(m) cos θm dm = 1).
  T D(const Vec3<T>& m) const {
    if (value(m.z) <= 0) return T(0.0);
    T a2 = alpha * alpha, c2 = m.z * m.z;
    T denom = c2 * (a2 - T(1.0)) + T(1.0);
    return a2 / (T(kPi) * denom * denom);
  }
  /// Smith Λ(w).
  T lambda(const Vec3<T>& w) const {
    T c2 = w.z * w.z;
    if (value(c2) <= 0) return T(1e30);
    T tan2 = microfacet_detail::max_zero(T(1.0) - c2) / c2;
    return (sqrt(T(1.0) + alpha * alpha * tan2) - T(1.0)) * T(0.5);
  }
  T G1(const Vec3<T>& w) const { return T(1.0) / (T(1.0) + lambda(w)); }
  /// Density of visible normals from w (w.z > 0), per solid angle of m.
  T D_visible(const Vec3<T>& w, const Vec3<T>& m) const {
    T wm = dot(w, m);
    if (value(wm) <= 0 || value(w.z) <= 0) return T(0.0);
    return G1(w) * wm * D(m) / w.z;
  }
  /// Samples a visible normal from w (w.z > 0).
  Vec3<T> sample_visible(const Vec3<T>& w, double u1, double u2) const {
    Vec3<T> wh = normalize(Vec3<T>(alpha * w.x, alpha * w.y, w.z));
    // Orthonormal basis around wh.
    T len2 = wh.x * wh.x + wh.y * wh.y;
    Vec3<T> t1 =
        value(len2) > 1e-14 ? Vec3<T>(-wh.y, wh.x, T(0.0)) / sqrt(len2) : Vec3<T>(T(1.0), T(0.0), T(0.0));
    Vec3<T> t2 = cross(wh, t1);
    double r = std::sqrt(u1), phi = 2 * kPi * u2;
    T p1 = T(r * std::cos(phi)), p2 = T(r * std::sin(phi));
    T s = T(0.5) * (T(1.0) + wh.z);
    p2 = (T(1.0) - s) * sqrt(T(std::max(0.0, 1.0 - value(p1 * p1)))) + s * p2;
    T p3 = safe_sqrt(T(1.0) - p1 * p1 - p2 * p2);
    Vec3<T> nh = t1 * p1 + t2 * p2 + wh * p3;
    return normalize(Vec3<T>(alpha * nh.x, alpha * nh.y, max_eps(nh.z)));
  }

 private:
  static T max_eps(const T& x) { return value(x) > 1e-6 ? x : T(1e-6); }
};

/// Beckmann's distribution: Gaussian slopes of variance α² / 2 per axis.
template <class T>
struct Beckmann {
  T alpha;

  /// D(m) = exp(−tan² θm / α²) / (π α² cos⁴ θm), per unit solid angle of m (∫ D(m) cos θm dm = 1).
  T D(const Vec3<T>& m) const {
    if (value(m.z) <= 0) return T(0.0);
    T a2 = alpha * alpha, c2 = m.z * m.z;
    T e = microfacet_detail::max_zero(T(1.0) - c2) / (c2 * a2);
    if (value(e) > 700) return T(0.0);  // exp underflows; also keeps c2² away from 0
    return exp(-e) / (T(kPi) * a2 * c2 * c2);
  }
  /// Smith Λ(w), exact: with a = 1 / (α tan θ), Λ = (erf(a) − 1) / 2 + exp(−a²) / (2 a √π).
  T lambda(const Vec3<T>& w) const {
    using std::erf;
    T c2 = w.z * w.z;
    if (value(c2) <= 0) return T(1e30);
    T tan2 = microfacet_detail::max_zero(T(1.0) - c2) / c2;
    if (value(tan2) <= 0) return T(0.0);
    T a = T(1.0) / (alpha * sqrt(tan2));
    // For a > 8, Λ < 1e-31 and 1 + Λ is 1 in double; a² would overflow where tan θ underflows.
    if (value(a) > 8) return T(0.0);
    return (erf(a) - T(1.0)) * T(0.5) + exp(-a * a) / (T(2.0 * std::sqrt(kPi)) * a);
  }
  /// Samples m from D(m) cos θm: its cdf in t = tan² θm is 1 − exp(−t / α²), so t = −α² ln(1 − u1), and
  /// φ = 2π u2. Exact, and m carries α's derivative.
  Vec3<T> sample(double u1, double u2) const {
    const double s = std::sqrt(-std::log1p(-std::min(u1, 1 - 0x1p-53))), phi = 2 * kPi * u2;
    T tan_theta = alpha * T(s);
    T cos_theta = T(1.0) / sqrt(T(1.0) + tan_theta * tan_theta);
    T sin_theta = tan_theta * cos_theta;
    return Vec3<T>(sin_theta * T(std::cos(phi)), sin_theta * T(std::sin(phi)), cos_theta);
  }
  /// Density of sample() per solid angle of m.
  T pdf(const Vec3<T>& m) const { return value(m.z) > 0 ? D(m) * m.z : T(0.0); }
};

/// The microfacet model of one rough material: its distribution and α, with Smith's height-correlated
/// masking-shadowing and the normal sampling the BSDFs use.
template <class T>
struct Microfacet {
  MicrofacetDistribution distribution;
  T alpha;

  bool beckmann() const { return distribution == MicrofacetDistribution::kBeckmann; }
  /// D(m) per unit solid angle of m, ∫ D(m) cos θm dm = 1.
  T D(const Vec3<T>& m) const { return beckmann() ? Beckmann<T>{alpha}.D(m) : Ggx<T>{alpha}.D(m); }
  /// Smith Λ(w).
  T lambda(const Vec3<T>& w) const {
    return beckmann() ? Beckmann<T>{alpha}.lambda(w) : Ggx<T>{alpha}.lambda(w);
  }
  T G1(const Vec3<T>& w) const { return T(1.0) / (T(1.0) + lambda(w)); }
  /// Height-correlated masking-shadowing.
  T G2(const Vec3<T>& wo, const Vec3<T>& wi) const { return T(1.0) / (T(1.0) + lambda(wo) + lambda(wi)); }

  /// Samples a microfacet normal m for wo (wo.z > 0): GGX its visible normals (density G1(wo) ⟨wo, m⟩ D(m) /
  /// cos θo), Beckmann D(m) cos θm. Returns false when m faces away from wo, a sample the caller rejects
  /// (Beckmann's normals ignore wo; GGX's visible normals face it up to rounding).
  bool sample(const Vec3<T>& wo, double u1, double u2, Vec3<T>& m) const {
    m = beckmann() ? Beckmann<T>{alpha}.sample(u1, u2) : Ggx<T>{alpha}.sample_visible(wo, u1, u2);
    return value(dot(wo, m)) > 0;
  }
  /// Density per solid angle of m of the normals sample() accepts for wo (wo.z > 0).
  T pdf(const Vec3<T>& wo, const Vec3<T>& m) const {
    if (!beckmann()) return Ggx<T>{alpha}.D_visible(wo, m);
    if (value(dot(wo, m)) <= 0) return T(0.0);
    return Beckmann<T>{alpha}.pdf(m);
  }
};

/// Exact Fresnel reflectance of a dielectric interface; cos_i > 0 on the side of the normal, eta = n_t / n_i
/// for light arriving from that side.
template <class T>
T fresnel_dielectric(T cos_i, T eta) {
  if (value(cos_i) < 0) {
    eta = T(1.0) / eta;
    cos_i = -cos_i;
  }
  T sin2_t = (T(1.0) - cos_i * cos_i) / (eta * eta);
  if (value(sin2_t) >= 1) return T(1.0);
  T cos_t = safe_sqrt(T(1.0) - sin2_t);
  T r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  T r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return (r_parl * r_parl + r_perp * r_perp) * T(0.5);
}

/// Schlick's approximation with a coloured reflectance at normal incidence.
template <class T>
Vec3<T> fresnel_schlick(const Vec3<T>& f0, const T& cos_i) {
  T c = T(1.0) - clamp_value(cos_i, 0.0, 1.0);
  T c5 = c * c * c * c * c;
  return f0 + (Vec3<T>(T(1.0)) - f0) * c5;
}

template <class T>
Vec3<T> reflect(const Vec3<T>& w, const Vec3<T>& m) {
  return m * (T(2.0) * dot(w, m)) - w;
}

/// Refraction of w (pointing away from the surface) through normal m; eta = n_t / n_i relative to the side of
/// m. Returns false on total internal reflection; etap is the ratio actually used.
template <class T>
bool refract(const Vec3<T>& w, Vec3<T> m, T eta, Vec3<T>& wt, T& etap) {
  T cos_i = dot(m, w);
  if (value(cos_i) < 0) {
    eta = T(1.0) / eta;
    cos_i = -cos_i;
    m = -m;
  }
  T sin2_t = (T(1.0) - cos_i * cos_i) / (eta * eta);
  if (value(sin2_t) >= 1) return false;
  T cos_t = safe_sqrt(T(1.0) - sin2_t);
  wt = -w / eta + m * (cos_i / eta - cos_t);
  etap = eta;
  return true;
}

}  // namespace vg
