#pragma once
// Appendix A (Fig. 12): a sampling decision that compares a random number with a parameter-dependent
// probability p(θ) is made with p(θ₀), and the sample is reweighted by p(θ)/p(θ₀) (or (1−p(θ))/(1−p(θ₀))):
// the primal is unchanged and the weight carries dp/dθ.
#include "core/scalar.h"

namespace vg {

template <class T>
struct DetachedChoice {
  bool first = false;  ///< the branch taken with probability p(θ₀)
  T weight{1.0};       ///< p(θ)/p(θ₀) or (1 − p(θ))/(1 − p(θ₀)); 1 at θ₀
};

template <class T>
DetachedChoice<T> choose_detached(double u, const T& p) {
  DetachedChoice<T> c;
  const double p0 = value(p);
  c.first = u < p0;
  c.weight = c.first ? p / T(p0) : (T(1.0) - p) / T(1.0 - p0);
  return c;
}

}  // namespace vg
