#pragma once
// Sampling warps from [0,1)² to directions and points, each with its pdf (templated where the warped
// quantity must carry derivatives).
#include "core/frame.h"

namespace vg {

/// Cosine-weighted hemisphere around +z; pdf with respect to solid angle = cos θ / π.
template <class T>
Vec3<T> sample_cosine_hemisphere(double u1, double u2) {
  // Concentric mapping (Shirley–Chiu), then lift to the hemisphere.
  double a = 2 * u1 - 1, b = 2 * u2 - 1, r, phi;
  if (a == 0 && b == 0) return Vec3<T>(T(0.0), T(0.0), T(1.0));
  if (std::abs(a) > std::abs(b))
    r = a, phi = (kPi / 4) * (b / a);
  else
    r = b, phi = kPi / 2 - (kPi / 4) * (a / b);
  double x = r * std::cos(phi), y = r * std::sin(phi);
  return Vec3<T>(T(x), T(y), T(std::sqrt(std::max(0.0, 1 - x * x - y * y))));
}
template <class T>
T pdf_cosine_hemisphere(const Vec3<T>& w) {
  return value(w.z) > 0 ? w.z * T(kInvPi) : T(0.0);
}

/// Uniform sphere; pdf = 1 / 4π.
inline Vec3d sample_uniform_sphere(double u1, double u2) {
  double z = 1 - 2 * u1, r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * u2;
  return {r * std::cos(phi), r * std::sin(phi), z};
}
constexpr double kUniformSpherePdf = 1.0 / (4 * kPi);

/// Uniform barycentrics (b1, b2) on a triangle; pdf = 1 / area.
inline Vec2d sample_uniform_triangle(double u1, double u2) {
  double s = std::sqrt(u1);
  return {1 - s, u2 * s};  // (b1, b2) with b0 = s (1 - u2)
}

/// von Mises–Fisher distribution around +z with concentration κ: pdf = κ e^{κ (cos θ - 1)} / (2π (1 -
/// e^{-2κ})). Sampling by inversion in the numerically stable form of Jakob 2012.
inline Vec3d sample_vmf(double kappa, double u1, double u2) {
  // e^{-2κ} underflows for κ > 372 (the default κ is 1000): libm's slow underflow path then cost 2 % of a
  // reparam render, for a term below 1e-300.
  const double tail = kappa > 350 ? 0.0 : std::exp(-2 * kappa);
  double w = 1 + std::log(u1 + (1 - u1) * tail) / kappa;
  w = std::clamp(w, -1.0, 1.0);
  double r = std::sqrt(std::max(0.0, 1 - w * w)), phi = 2 * kPi * u2;
  return {r * std::cos(phi), r * std::sin(phi), w};
}
template <class T>
T pdf_vmf(double kappa, const T& cos_theta) {
  return T(kappa / (2 * kPi * -std::expm1(-2 * kappa))) * exp(T(kappa) * (cos_theta - T(1.0)));
}

}  // namespace vg
