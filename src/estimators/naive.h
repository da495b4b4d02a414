#pragma once
#include "estimators/estimator.h"

namespace vg {

/// `naive`: forward-mode AD through the path tracer (T = Jet<1>). Exact in expectation for parameters that
/// move no discontinuity; misses the boundary term of ALGORITHMS.md §1 for those that do.
class NaiveEstimator : public Estimator {
 public:
  std::string name() const override { return "naive"; }
  std::string description() const override {
    return "forward-mode AD through the path tracer; misses the boundary term";
  }
  Estimate run(const EstimateRequest& request) const override;
};

}  // namespace vg
