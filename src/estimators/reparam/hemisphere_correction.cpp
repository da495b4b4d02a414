#include "estimators/reparam/hemisphere_correction.h"

#include <algorithm>
#include <cmath>

namespace vg {

double HemisphereCorrection::integrate(double kappa, double cos_mu) {
  // The vMF around μ is symmetric about μ: integrate over t = μ · ω by inverting its CDF (u ↦ t), and for
  // each t take the fraction of the circle {ω : μ · ω = t} that lies above the horizon.
  const double sin_mu = std::sqrt(std::max(0.0, 1 - cos_mu * cos_mu));
  const int n = 2048;
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const double u = (k + 0.5) / n;
    const double t = std::clamp(1 + std::log(u + (1 - u) * std::exp(-2 * kappa)) / kappa, -1.0, 1.0);
    const double s = std::sqrt(std::max(0.0, 1 - t * t));
    double fraction;
    // ω.z = t cos θμ + s sin θμ cos φ > 0  ⇔  cos φ > −t cos θμ / (s sin θμ).
    if (s * sin_mu < 1e-15)
      fraction = t * cos_mu > 0 ? 1.0 : (t * cos_mu < 0 ? 0.0 : 0.5);
    else
      fraction = std::acos(std::clamp(-t * cos_mu / (s * sin_mu), -1.0, 1.0)) / kPi;
    sum += fraction;
  }
  return sum / n;
}

HemisphereCorrection::HemisphereCorrection(double kappa, int entries) : kappa_(kappa), table_(entries) {
  for (int i = 0; i < entries; ++i) table_[i] = integrate(kappa, -1.0 + 2.0 * i / (entries - 1));
}

}  // namespace vg
