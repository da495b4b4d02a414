#pragma once
// Appendix D (Eq. 34): C(μ) = ∫_H k(μ, ω) dω, the share of the vMF kernel around μ that falls in the upper
// hemisphere H. BSDF sampling only proposes outer directions ω in H, so the convolution estimator divides by
// C to stay unbiased (Eq. 35–37). C depends only on κ and cos θ_μ = μ · n: tabulated once per κ.
#include <algorithm>
#include <vector>

#include "core/scalar.h"

namespace vg {

class HemisphereCorrection {
 public:
  explicit HemisphereCorrection(double kappa, int entries = 1025);
  double kappa() const { return kappa_; }

  /// C for cos θ_μ in [-1, 1], by numerical integration (what the table holds).
  static double integrate(double kappa, double cos_mu);

  /// Linear interpolation in the table; in T so that derivatives of μ pass through.
  template <class T>
  T operator()(const T& cos_mu) const {
    const double c = std::clamp(value(cos_mu), -1.0, 1.0);
    const double x = (c + 1) * 0.5 * (table_.size() - 1);
    const size_t i = std::min(table_.size() - 2, size_t(x));
    const double slope = (table_[i + 1] - table_[i]) * 0.5 * (table_.size() - 1);
    return T(table_[i]) + (cos_mu - T(-1.0 + 2.0 * double(i) / (table_.size() - 1))) * T(slope);
  }

 private:
  double kappa_;
  std::vector<double> table_;
};

}  // namespace vg
