#pragma once
// The elementary functions of the adjoint pass's two scalars, Sparse (core/sparse_scalar.h) and Reverse
// (core/reverse_scalar.h), written once: f(a) and f'(a) as ceres/jet.h defines them, handed to the scalar's
// own chain rule, with_slope(x, value, slope) for one operand and with_slopes(x, y, value, ∂/∂x, ∂/∂y) for
// two.
#include <cmath>
#include <type_traits>

#include "core/reverse_scalar.h"
#include "core/sparse_scalar.h"

namespace vg {

template <class S>
concept AdjointScalar = std::is_same_v<S, Sparse> || std::is_same_v<S, Reverse>;

// Comparisons look at values only, as Jet's do: a branch is taken at θ₀.
#define VG_ADJOINT_COMPARE(op)               \
  template <AdjointScalar S>                 \
  bool operator op(const S& x, const S& y) { \
    return x.a op y.a;                       \
  }                                          \
  template <AdjointScalar S>                 \
  bool operator op(const S& x, double s) {   \
    return x.a op s;                         \
  }                                          \
  template <AdjointScalar S>                 \
  bool operator op(double s, const S& y) {   \
    return s op y.a;                         \
  }
VG_ADJOINT_COMPARE(<)
VG_ADJOINT_COMPARE(>)
VG_ADJOINT_COMPARE(<=)
VG_ADJOINT_COMPARE(>=)
VG_ADJOINT_COMPARE(==)
VG_ADJOINT_COMPARE(!=)
#undef VG_ADJOINT_COMPARE

inline Sparse with_slope(const Sparse& x, double value, double slope) { return scaled(x, value, slope); }
inline Sparse with_slopes(const Sparse& x, const Sparse& y, double value, double wx, double wy) {
  return Sparse(value, combine(wx, x.v, wy, y.v));
}
inline Reverse with_slope(const Reverse& x, double value, double slope) { return unary(x, value, slope); }
inline Reverse with_slopes(const Reverse& x, const Reverse& y, double value, double wx, double wy) {
  return binary(x, y, value, wx, wy);
}

template <AdjointScalar S>
S sqrt(const S& x) {
  const double s = std::sqrt(x.a);
  return with_slope(x, s, 0.5 / s);
}
template <AdjointScalar S>
S cbrt(const S& x) {
  const double c = std::cbrt(x.a);
  return with_slope(x, c, 1.0 / (3.0 * c * c));
}
template <AdjointScalar S>
S exp(const S& x) {
  const double e = std::exp(x.a);
  return with_slope(x, e, e);
}
template <AdjointScalar S>
S expm1(const S& x) {
  return with_slope(x, std::expm1(x.a), std::exp(x.a));
}
template <AdjointScalar S>
S log(const S& x) {
  return with_slope(x, std::log(x.a), 1.0 / x.a);
}
template <AdjointScalar S>
S log1p(const S& x) {
  return with_slope(x, std::log1p(x.a), 1.0 / (1.0 + x.a));
}
template <AdjointScalar S>
S cos(const S& x) {
  return with_slope(x, std::cos(x.a), -std::sin(x.a));
}
template <AdjointScalar S>
S sin(const S& x) {
  return with_slope(x, std::sin(x.a), std::cos(x.a));
}
template <AdjointScalar S>
S tan(const S& x) {
  const double t = std::tan(x.a);
  return with_slope(x, t, 1.0 + t * t);
}
template <AdjointScalar S>
S acos(const S& x) {
  return with_slope(x, std::acos(x.a), -1.0 / std::sqrt(1.0 - x.a * x.a));
}
template <AdjointScalar S>
S asin(const S& x) {
  return with_slope(x, std::asin(x.a), 1.0 / std::sqrt(1.0 - x.a * x.a));
}
template <AdjointScalar S>
S atan(const S& x) {
  return with_slope(x, std::atan(x.a), 1.0 / (1.0 + x.a * x.a));
}
template <AdjointScalar S>
S erf(const S& x) {
  return with_slope(x, std::erf(x.a), 2.0 / std::sqrt(3.14159265358979323846) * std::exp(-x.a * x.a));
}
// As Jet: the slope is copysign(1, a), so −1 at −0.
template <AdjointScalar S>
S abs(const S& x) {
  return std::signbit(x.a) ? -x : x;
}
template <AdjointScalar S>
S fabs(const S& x) {
  return abs(x);
}
template <AdjointScalar S>
S floor(const S& x) {
  return S(std::floor(x.a));
}
template <AdjointScalar S>
S ceil(const S& x) {
  return S(std::ceil(x.a));
}
// d atan2(y, x) = (x dy − y dx) / (x² + y²)
template <AdjointScalar S>
S atan2(const S& y, const S& x) {
  const double r2 = x.a * x.a + y.a * y.a;
  return with_slopes(y, x, std::atan2(y.a, x.a), x.a / r2, -y.a / r2);
}
template <AdjointScalar S>
S hypot(const S& x, const S& y) {
  const double h = std::hypot(x.a, y.a);
  return with_slopes(x, y, h, x.a / h, y.a / h);
}
template <AdjointScalar S>
S pow(const S& x, double p) {
  return with_slope(x, std::pow(x.a, p), p * std::pow(x.a, p - 1.0));
}
template <AdjointScalar S>
S pow(double b, const S& x) {
  const double v = std::pow(b, x.a);
  if (b == 0 && x.a > 0) return S(0.0);  // as Jet: 0^x is 0, and flat, for x > 0
  return with_slope(x, v, std::log(b) * v);
}
template <AdjointScalar S>
S pow(const S& x, const S& p) {
  const double v = std::pow(x.a, p.a);
  if (x.a == 0 && p.a >= 1)  // as Jet: the exponent's term (its log 0) drops out
    return with_slope(x, v, p.a * std::pow(x.a, p.a - 1.0));
  return with_slopes(x, p, v, p.a * std::pow(x.a, p.a - 1.0), std::log(x.a) * v);
}
// As Jet: a NaN second argument gives the first; a tie gives the second.
template <AdjointScalar S>
S fmin(const S& x, const S& y) {
  return (std::isnan(y.a) || x.a < y.a) ? x : y;
}
template <AdjointScalar S>
S fmax(const S& x, const S& y) {
  return (std::isnan(y.a) || x.a > y.a) ? x : y;
}
template <AdjointScalar S>
bool isfinite(const S& x) {
  return std::isfinite(x.a);
}
template <AdjointScalar S>
bool isnan(const S& x) {
  return std::isnan(x.a);
}

}  // namespace vg
