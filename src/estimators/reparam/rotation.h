#pragma once
// The differentiable rotation of Appendix B (Eq. 29–30): R maps ωa to ωb, with
//   R = α I + [β]× + β βᵀ / (1 + α),   α = ωa · ωb,   β = ωa × ωb.
// Unlike Rodrigues' formula it needs no normalised axis, so it is defined (and differentiable) at ωa = ωb,
// where it is the identity. With ωa = detach(ωP) and ωb = ωP(θ) it is exactly the identity at θ₀ and its
// derivative moves ωP0 like the occluder point (Eq. 19).
#include "core/vec3.h"

namespace vg {

template <class T>
struct Rotation {
  Vec3<T> row[3];
  Vec3<T> apply(const Vec3<T>& v) const { return {dot(row[0], v), dot(row[1], v), dot(row[2], v)}; }
  static Rotation identity() {
    Rotation r;
    r.row[0] = Vec3<T>(T(1.0), T(0.0), T(0.0));
    r.row[1] = Vec3<T>(T(0.0), T(1.0), T(0.0));
    r.row[2] = Vec3<T>(T(0.0), T(0.0), T(1.0));
    return r;
  }
};

/// Smallest 1 + α for which the rotation is built; nearer to antiparallel the formula divides by ~0, and the
/// identity (no reparameterization) is returned instead.
constexpr double kRotationAntiparallelGuard = 1e-6;

/// R with R ωa = ωb (both unit).
template <class T>
Rotation<T> rotation_between(const Vec3<T>& a, const Vec3<T>& b) {
  const T alpha = dot(a, b);
  if (value(alpha) + 1.0 < kRotationAntiparallelGuard) return Rotation<T>::identity();
  const Vec3<T> beta = cross(a, b);
  const T inv = T(1.0) / (T(1.0) + alpha);
  Rotation<T> r;
  // α I + [β]× + β βᵀ / (1 + α), row by row.
  r.row[0] =
      Vec3<T>(alpha + beta.x * beta.x * inv, -beta.z + beta.x * beta.y * inv, beta.y + beta.x * beta.z * inv);
  r.row[1] =
      Vec3<T>(beta.z + beta.y * beta.x * inv, alpha + beta.y * beta.y * inv, -beta.x + beta.y * beta.z * inv);
  r.row[2] =
      Vec3<T>(-beta.y + beta.z * beta.x * inv, beta.x + beta.z * beta.y * inv, alpha + beta.z * beta.z * inv);
  return r;
}

/// rotation_between(detach(b), b) for a b of unit length to first order, in the form its first order takes:
/// I + [β]× with β = detach(b) × b. At θ₀ α = 1 and β = 0, so ∂α = detach(b) · ∂b = ½ ∂|b|² = 0 and β βᵀ's
/// derivative vanishes with β: Eq. 29's value and first derivative are the identity's and [∂β]×, which is all
/// that this project's scalars carry. About a third of the tape operations of Eq. 29's rows, in every
/// reparameterized integral.
template <class T>
Rotation<T> rotation_from_detached(const Vec3<T>& b) {
  const Vec3<T> beta = cross(detach(b), b);  // zero in value: a vector's cross product with itself
  Rotation<T> r;
  r.row[0] = Vec3<T>(T(1.0), -beta.z, beta.y);
  r.row[1] = Vec3<T>(beta.z, T(1.0), -beta.x);
  r.row[2] = Vec3<T>(-beta.y, beta.x, T(1.0));
  return r;
}

/// The rotation that follows the point P(θ) seen from x(θ): maps detach(ωP) to ωP(θ) (paper §4.3).
template <class T>
Rotation<T> rotation_following(const Vec3<T>& x, const Vec3<T>& p) {
  return rotation_from_detached(normalize(p - x));
}

/// The same without ωP's motion along the unit direction t: for an edge whose tangent is t (the image's
/// edge direction as a direction at the camera), the rotation that moves the edge across itself as P's motion
/// does, without the component that slides it along itself (footprint_edge.h). ωP's velocity is projected on
/// m = ωP0 × t, the tangent-plane direction across the edge (not on the image normal's direction: off the
/// optical axis the two are not the same, and a point moving along a horizontal edge would keep a vertical
/// part). At θ₀ the rotation is the identity, as rotation_following's is: w − w0 is zero in value.
template <class T>
Rotation<T> rotation_following_across(const Vec3<T>& x, const Vec3<T>& p, const Vec3d& t) {
  const Vec3<T> w = normalize(p - x);
  const Vec3<T> w0 = detach(w);
  const Vec3<T> m(normalize(cross(value(w), t)));
  return rotation_from_detached(w0 + m * dot(m, w - w0));  // w0 in value; unit to first order (m ⊥ w0)
}

}  // namespace vg
