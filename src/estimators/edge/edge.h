#pragma once
#include "estimators/estimator.h"

namespace vg {

/// `edge`: Li et al. 2018 edge sampling. Interior term by forward-mode AD (as naive), plus the primary
/// boundary term by sampling the silhouette and shading edges seen from the camera. Secondary edges (shadows,
/// reflections) are not implemented yet: they get no boundary term.
class EdgeEstimator : public Estimator {
 public:
  std::string name() const override { return "edge"; }
  std::string description() const override {
    return "Li et al. 2018 edge sampling: AD interior + primary and secondary edges (linear edge scan)";
  }
  void check_supported(const Scene& scene, const Parameter* param) const override;
  Estimate run(const EstimateRequest& request) const override;
};

}  // namespace vg
