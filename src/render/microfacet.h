#pragma once
// The GGX (Trowbridge–Reitz) microfacet distribution in the local frame (normal +z), isotropic α, with
// visible-normal sampling (Heitz 2018). Templated so that α and the directions carry derivatives.
#include "core/frame.h"

namespace vg {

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
    T tan2 = max_zero(T(1.0) - c2) / c2;
    return (sqrt(T(1.0) + alpha * alpha * tan2) - T(1.0)) * T(0.5);
  }
  T G1(const Vec3<T>& w) const { return T(1.0) / (T(1.0) + lambda(w)); }
  /// Height-correlated masking-shadowing.
  T G2(const Vec3<T>& wo, const Vec3<T>& wi) const { return T(1.0) / (T(1.0) + lambda(wo) + lambda(wi)); }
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
  static T max_zero(const T& x) { return value(x) > 0 ? x : T(0.0); }
  static T max_eps(const T& x) { return value(x) > 1e-6 ? x : T(1e-6); }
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
