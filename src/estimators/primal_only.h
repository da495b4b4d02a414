#pragma once
#include "estimators/estimator.h"

namespace vg {

/// `none`: the primal image only, with T = double.
class PrimalOnlyEstimator : public Estimator {
 public:
  std::string name() const override { return "none"; }
  std::string description() const override { return "primal image only (T = double), no gradient"; }
  bool differentiates() const override { return false; }
  Estimate run(const EstimateRequest& request) const override;
};

}  // namespace vg
