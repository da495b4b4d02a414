#pragma once
// Convolution of an emitter integral (§4.2 applied to next-event estimation, as §6 suggests for emitters of
// large solid angle): with k a Gaussian over the emitter's uv square and C(uv) = ∫_[0,1]² k(uv | u_o) du_o,
//   ∫ f(ω) dω = ∫_[0,1]² du_o ∫ f(ω) k(uv(ω) | u_o) / C(uv(ω)) dω,
// exact for every θ when uv(ω) is the emitter's map at θ₀ seen from the shading point at θ₀ (f vanishes off
// the emitter and C > 0 everywhere). The inner integral has small support, so its rotation follows the
// piece of occluder outline near the outer sample u_o, not the mean of hits spread over the whole emitter.
#include <cmath>
#include <optional>
#include <vector>

#include "core/vec3.h"
#include "scene/scene.h"

namespace vg {

/// A planar emitter whose uv is one affine map over all its triangles, covering exactly [0,1]² (the
/// rectangle generator, under any transform), at θ₀: P(u, v) = origin + u du + v dv.
struct EmitterPlane {
  Vec3d origin, du, dv;
  Vec3d normal;  ///< unit, the front (emitting) side of the triangles' winding
  double area;   ///< |du × dv|: world area per unit of uv area

  /// The plane of mesh m with positions P, or nothing when m is not such a parallelogram.
  static std::optional<EmitterPlane> of(const Mesh& m, const std::vector<Vec3d>& P);

  Vec3d point(double u, double v) const { return origin + du * u + dv * v; }

  /// Where the ray x0 + t w (w unit) meets the plane: uv, t and the cosine at the emitter; false when w is
  /// parallel to the plane or the plane is behind.
  template <class T>
  bool trace(const Vec3d& x0, const Vec3<T>& w, T& u, T& v, T& t, T& cos) const {
    const T dn = dot(Vec3<T>(normal), w);
    const double h = dot(normal, origin - x0);
    if (!(std::abs(value(dn)) > 1e-12)) return false;
    t = T(h) / dn;
    if (!(value(t) > 0)) return false;
    const Vec3<T> q = Vec3<T>(x0 - origin) + w * t;
    // uv from the dual basis of (du, dv) in the plane.
    const double a = dot(du, du), b = dot(du, dv), c = dot(dv, dv), det = a * c - b * b;
    const T qu = dot(q, Vec3<T>(du)), qv = dot(q, Vec3<T>(dv));
    u = (qu * T(c) - qv * T(b)) / T(det);
    v = (qv * T(a) - qu * T(b)) / T(det);
    cos = abs(dn);
    return true;
  }
};

/// Emitter e's rectangle with its mesh at positions P, or none when e is not an area light or its mesh not
/// such a rectangle: the test of ReparamContext (at θ₀) and of first_emitter_not_a_rectangle.
std::optional<EmitterPlane> emitter_rectangle(const Scene& scene, const Emitter& e,
                                              const std::vector<Vec3d>& P);

/// The first emitter of `scene` (at its file's positions) that is not such a rectangle, or null. With one,
/// the emitter convolution leaves every emitter integral as light samples (ReparamContext).
const Emitter* first_emitter_not_a_rectangle(const Scene& scene);

/// The Gaussian kernel over uv, isotropic in the plane: σ_world along both axes.
struct UvKernel {
  double su, sv;  ///< σ in u and v

  UvKernel(const EmitterPlane& plane, double sigma_world)
      : su(sigma_world / length(plane.du)), sv(sigma_world / length(plane.dv)) {}

  /// A draw of uv' ~ k(· | u_o) from two uniforms (Box–Muller).
  void sample(double uo, double vo, double r1, double r2, double& u, double& v) const {
    const double rad = std::sqrt(-2.0 * std::log(std::max(r1, 1e-300))), phi = 2 * M_PI * r2;
    u = uo + su * rad * std::cos(phi);
    v = vo + sv * rad * std::sin(phi);
  }

  template <class T>
  T density(const T& u, const T& v, double uo, double vo) const {
    const T x = (u - T(uo)) / T(su), y = (v - T(vo)) / T(sv);
    return exp(-(x * x + y * y) * T(0.5)) / T(2 * M_PI * su * sv);
  }

  /// C(uv): the mass over the unit square of the kernel centred at uv (symmetric, so = ∫ k(uv | u_o) du_o).
  template <class T>
  T mass_over_square(const T& u, const T& v) const {
    return axis_mass(u, su) * axis_mass(v, sv);
  }

 private:
  template <class T>
  static T axis_mass(const T& x, double s) {
    using std::erf;
    const double k = 1.0 / (s * std::sqrt(2.0));
    return (erf((T(1.0) - x) * T(k)) + erf(x * T(k))) * T(0.5);
  }
};

}  // namespace vg
