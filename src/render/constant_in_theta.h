#pragma once
// The one fork of "constant in θ, so evaluate in double" (docs/design.md § The scalar type). With T a Jet or
// Sparse, a quantity none of whose inputs carries a derivative has a zero derivative, and computing it in
// double gives the value T would compute, bit for bit, without the derivative half. Every place that makes
// this choice (a path vertex of naive's and edge's tracer, reparam's vertex and each of its integrals) writes
// its body once, generic in U, and lets evaluate_in_double_where pick U.
#include <type_traits>

#include "core/scalar.h"
#include "core/vec3.h"

namespace vg {

/// x in U: itself for U = T, its value for U = double.
template <class U, class X>
auto in_scalar(const X& x) {
  if constexpr (std::is_same_v<U, double>)
    return value(x);
  else
    return x;
}

/// f(U{}) with U = double where `constant` holds (nothing f reads depends on θ), else U = T; both calls must
/// return the same type. For T = double there is one branch.
template <class T, class F>
decltype(auto) evaluate_in_double_where(bool constant, const F& f) {
  if constexpr (!std::is_same_v<T, double>)
    if (constant) return f(double{});
  return f(T{});
}

}  // namespace vg
