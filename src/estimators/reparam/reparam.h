#pragma once
#include "estimators/estimator.h"
#include "scene/accel.h"

namespace vg {

/// "--emitter-convolution: emitter 'sky' is not a rectangle, …" when the option is set and an emitter is not
/// a rectangle (for reparam and hybrid, named by `estimator`).
std::vector<std::string> emitter_convolution_warnings(const Scene& scene, const EstimatorOptions& options,
                                                      const std::string& estimator);

/// `reparam`: Loubet, Holzschuch, Jakob 2019 — rotation reparameterization of every small-support integral,
/// vMF convolution of large-support BSDF integrals, path-pair control variates. One sample is a pair of
/// paths.
class ReparamEstimator : public Estimator {
 public:
  std::string name() const override { return "reparam"; }
  std::string description() const override {
    return "Loubet et al. 2019: rotation reparameterization, vMF convolution, path-pair control variates";
  }
  void check_supported(const Scene& scene, std::span<const Parameter> params) const override;
  std::vector<std::string> warnings(const Scene& scene) const override {
    return uniform_area_light_warnings(scene, "reparam");
  }
  std::vector<std::string> option_warnings(const Scene& scene,
                                           const EstimatorOptions& options) const override {
    return emitter_convolution_warnings(scene, options, "reparam");
  }
  Estimate run(const EstimateRequest& request) const override;
};

/// The largest PixelFilter::border_slope reparam takes (the tent of radius 1). Its weight's derivative
/// ∇f · v / f has a variance that diverges logarithmically at the filter's radius, by this factor
/// (results/README.md § pixel filters: reparam's error grows with it; the default Gaussian's is 0.055).
constexpr double kMaxFilterBorderSlope = 1.0;

/// Throws Unsupported naming the filter when reparam's pixel weight cannot use it: the box (a jump), or a
/// filter steeper at its radius than kMaxFilterBorderSlope (with the smallest radius that would do).
void refuse_steep_pixel_filters(const FilterSpec& spec);

/// The reparameterized path tracer's estimate with these options (the hybrid estimator turns `pixel` off),
/// on `accel` when given (it must be built over the scene at θ₀), else on one built here.
Estimate run_reparam(const EstimateRequest& request, const ReparamOptions& options,
                     const Accel* accel = nullptr);

}  // namespace vg
