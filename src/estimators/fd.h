#pragma once
#include "estimators/estimator.h"

namespace vg {

/// `fd`: central differences (I(θ₀ + h) − I(θ₀ − h)) / 2h with common random numbers: both renders use the
/// same seed, so every sample reads the same numbers (ALGORITHMS.md §2). Each side is the exact scene at
/// θ₀ ± h, with its own Embree scene. The primal it reports is (I(θ₀ + h) + I(θ₀ − h)) / 2.
class FiniteDifferenceEstimator : public Estimator {
 public:
  std::string name() const override { return "fd"; }
  std::string description() const override {
    return "central finite differences at theta0 +- h (--fd-eps) with common random numbers";
  }
  Estimate run(const EstimateRequest& request) const override;
};

}  // namespace vg
