#pragma once
#include "estimators/estimator.h"
#include "estimators/reparam/reparam.h"

namespace vg {

/// `hybrid`: each integral by the method the paper (§7) says suits it. The pixel integral's boundary term by
/// primary edge sampling (Li et al. 2018; edges seen from the camera are cheap to find), every emitter and
/// BSDF integral reparameterized as in `reparam` (auxiliary rays, rotation, convolution, path-pair control
/// variates), the interior by AD. The pixel integral is not reparameterized, so nothing is counted twice.
class HybridEstimator : public Estimator {
 public:
  std::string name() const override { return "hybrid"; }
  std::string description() const override {
    return "primary edge sampling for the pixel integral + reparameterization of every other integral";
  }
  void check_supported(const Scene& scene, std::span<const Parameter> params) const override;
  std::vector<std::string> warnings(const Scene& scene) const override {
    return uniform_area_light_warnings(scene, "hybrid");
  }
  std::vector<std::string> option_warnings(const Scene& scene,
                                           const EstimatorOptions& options) const override {
    return emitter_convolution_warnings(scene, options, "hybrid");
  }
  Estimate run(const EstimateRequest& request) const override;
};

}  // namespace vg
