#include "estimators/reparam/hemisphere_correction.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vg {

namespace {

// The vMF around μ is symmetric about μ: C is an integral over t = μ · ω, taken at the quantiles of t
// (inverse CDF of the vMF), and for each t over the fraction of the circle {ω : μ · ω = t} above the horizon.
struct Quantiles {
  std::vector<double> t, s;  // t and sqrt(1 − t²)
  Quantiles(double kappa, int n) : t(n), s(n) {
    const double e = std::exp(-2 * kappa);
    for (int k = 0; k < n; ++k) {
      const double u = (k + 0.5) / n;
      t[k] = std::clamp(1 + std::log(u + (1 - u) * e) / kappa, -1.0, 1.0);
      s[k] = std::sqrt(std::max(0.0, 1 - t[k] * t[k]));
    }
  }
  double correction(double cos_mu) const {
    const double sin_mu = std::sqrt(std::max(0.0, 1 - cos_mu * cos_mu));
    double sum = 0;
    for (size_t k = 0; k < t.size(); ++k) {
      // ω.z = t cos θμ + s sin θμ cos φ > 0  ⇔  cos φ > −t cos θμ / (s sin θμ).
      if (s[k] * sin_mu < 1e-15)
        sum += t[k] * cos_mu > 0 ? 1.0 : (t[k] * cos_mu < 0 ? 0.0 : 0.5);
      else
        sum += std::acos(std::clamp(-t[k] * cos_mu / (s[k] * sin_mu), -1.0, 1.0)) / kPi;
    }
    return sum / double(t.size());
  }
};

constexpr int kQuantiles = 2048;

}  // namespace

double HemisphereCorrection::integrate(double kappa, double cos_mu) {
  return Quantiles(kappa, kQuantiles).correction(cos_mu);
}

HemisphereCorrection::HemisphereCorrection(double kappa, int entries) : kappa_(kappa), table_(entries) {
  const Quantiles q(kappa, kQuantiles);
  for (int i = 0; i < entries; ++i) table_[i] = q.correction(-1.0 + 2.0 * i / (entries - 1));
}

}  // namespace vg
