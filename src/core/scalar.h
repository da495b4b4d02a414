#pragma once
// The scalar type T that scene evaluation is templated on: double for the primal and for finite differences,
// ceres::Jet<double, N> for forward-mode derivatives (docs/design.md § The scalar type).
#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/adjoint_functions.h"

namespace vg {

template <int N>
using Jet = ceres::Jet<double, N>;
using Dual = Jet<1>;  // one parameter: a gradient image

/// The derivative widths the estimators are compiled for: a pass carries the derivatives of up to
/// kMaxJetWidth parameters at once (many_params.h chooses the widths of a list's passes).
inline constexpr int kJetWidths[] = {1, 4, 16};
inline constexpr int kMaxJetWidth = 16;

/// f(std::integral_constant<int, N>{}) for the compiled width N = n; throws on any other n.
template <class F>
decltype(auto) with_jet_width(int n, F&& f) {
  switch (n) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 16:
      return f(std::integral_constant<int, 16>{});
  }
  throw std::logic_error("no estimator is compiled for " + std::to_string(n) + " derivatives at once");
}

template <class T>
struct is_jet : std::false_type {};
template <int N>
struct is_jet<ceres::Jet<double, N>> : std::true_type {};
template <class T>
inline constexpr bool is_jet_v = is_jet<T>::value;

/// Whether T is the adjoint pass's sparse dual (core/sparse_scalar.h).
template <class T>
inline constexpr bool is_sparse_v = std::is_same_v<T, Sparse>;
/// Whether T is reparam's adjoint-pass scalar, recorded on a tape (core/reverse_scalar.h).
template <class T>
inline constexpr bool is_reverse_v = std::is_same_v<T, Reverse>;

// Number of derivative components carried by T (0 for double; Sparse has no fixed number: see its partials).
template <class T>
struct derivative_count : std::integral_constant<int, 0> {};
template <int N>
struct derivative_count<ceres::Jet<double, N>> : std::integral_constant<int, N> {};

/// The primal part of a scalar: what the θ₀ computation sees.
inline double value(double x) { return x; }
template <int N>
inline double value(const ceres::Jet<double, N>& x) {
  return x.a;
}

inline double value(const Sparse& x) { return x.a; }
inline double value(const Reverse& x) { return x.a; }

/// Derivative component k (0 for double).
inline double derivative(double, int) { return 0.0; }
inline double derivative(const Sparse& x, int k) {
  auto it = std::lower_bound(x.v.begin(), x.v.end(), uint32_t(k),
                             [](const Partial& p, uint32_t i) { return p.index < i; });
  return it != x.v.end() && it->index == uint32_t(k) ? it->d : 0.0;
}
template <int N>
inline double derivative(const ceres::Jet<double, N>& x, int k) {
  return x.v[k];
}

/// detach(x): the same value with its derivatives dropped ("evaluated at θ₀", paper §3).
template <class T>
inline T detach(const T& x) {
  return T(value(x));
}

/// A scalar that is θ itself in derivative slot k (for T = double: just the value).
template <class T>
inline T seed_variable(double v, int k) {
  if constexpr (is_jet_v<T> || is_sparse_v<T> || is_reverse_v<T>)
    return T(v, k);
  else
    return T(v);
}

/// True when some derivative component is non-zero (never for double).
inline bool has_derivative(double) { return false; }
template <int N>
inline bool has_derivative(const ceres::Jet<double, N>& x) {
  for (int k = 0; k < N; ++k)
    if (x.v[k] != 0) return true;
  return false;
}

inline bool has_derivative(const Sparse& x) {
  for (const Partial& p : x.v)
    if (p.d != 0) return true;
  return false;
}
/// For Reverse: whether x depends on a parameter through some operation (its derivative may still be zero:
/// the tape does not know until the sweep). Leaves whose partials are all zero are constants.
inline bool has_derivative(const Reverse& x) { return !x.constant(); }

/// x's derivative with value zero: what θ adds to x to first order.
template <class T>
inline T tangent(const T& x) {
  return x - value(x);
}

/// True when the value and every derivative are finite.
inline bool all_finite(double x) { return std::isfinite(x); }
inline bool all_finite(const Sparse& x) {
  if (!std::isfinite(x.a)) return false;
  for (const Partial& p : x.v)
    if (!std::isfinite(p.d)) return false;
  return true;
}
/// For Reverse, the value only: its derivatives exist after the sweep, which drops non-finite ones itself.
inline bool all_finite(const Reverse& x) { return std::isfinite(x.a); }
template <int N>
inline bool all_finite(const ceres::Jet<double, N>& x) {
  if (!std::isfinite(x.a)) return false;
  for (int k = 0; k < N; ++k)
    if (!std::isfinite(x.v[k])) return false;
  return true;
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kInvPi = 1.0 / kPi;

inline double deg_to_rad(double d) { return d * kPi / 180.0; }

// Unified maths for both scalar kinds: ceres provides the Jet overloads found by ADL.
using std::abs;
using std::acos;
using std::atan2;
using std::cos;
using std::exp;
using std::log;
using std::pow;
using std::sin;
using std::sqrt;

template <class T>
inline T safe_sqrt(const T& x) {
  return value(x) > 0.0 ? sqrt(x) : T(0.0);
}
template <class T>
inline T clamp_value(const T& x, double lo, double hi) {
  if (value(x) < lo) return T(lo);
  if (value(x) > hi) return T(hi);
  return x;
}
template <class T>
inline T sqr(const T& x) {
  return x * x;
}

}  // namespace vg
