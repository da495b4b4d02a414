#pragma once
#include "estimators/estimator.h"

namespace vg {

/// `edge`: Li et al. 2018 edge sampling. Interior term by forward-mode AD (as naive), plus the primary
/// boundary term (silhouette and crease edges seen from the camera) and the secondary one (edges seen from
/// path vertices: shadows, reflections), each a separately budgeted pass.
class EdgeEstimator : public Estimator {
 public:
  std::string name() const override { return "edge"; }
  std::string description() const override {
    return "Li et al. 2018 edge sampling: AD interior + primary and secondary edges (edge hierarchy)";
  }
  void check_supported(const Scene& scene, std::span<const Parameter> params) const override;
  Estimate run(const EstimateRequest& request) const override;
};

}  // namespace vg
