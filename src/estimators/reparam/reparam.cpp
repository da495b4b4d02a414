#include "estimators/reparam/reparam.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "estimators/param_passes.h"
#include "estimators/reparam/emitter_kernel.h"
#include "estimators/reparam/reparam_tracer.h"
#include "render/render_image.h"

namespace vg {

std::vector<std::string> emitter_convolution_warnings(const Scene& scene, const EstimatorOptions& options,
                                                      const std::string& estimator) {
  if (!options.reparam.emitter_convolution) return {};
  const Emitter* e = first_emitter_not_a_rectangle(scene);
  if (!e) return {};
  return {"--emitter-convolution: emitter '" + e->name + "' is not a rectangle, so " + estimator +
          "'s emitter integrals stay light samples in this scene (the option changes nothing)"};
}

namespace {

// C(μ) tables are built once per κ and kept for the process.
const HemisphereCorrection& correction_for(double kappa) {
  static std::mutex mutex;
  static std::map<double, std::unique_ptr<HemisphereCorrection>> tables;
  std::lock_guard<std::mutex> lock(mutex);
  auto& t = tables[kappa];
  if (!t) t = std::make_unique<HemisphereCorrection>(kappa);
  return *t;
}

}  // namespace

void ReparamEstimator::check_supported(const Scene& scene, std::span<const Parameter> params) const {
  refuse_point_lights(scene, "reparam",
                      "reparameterization needs emitters of finite extent (paper §6): use smooth_area or "
                      "vmf_directional");
  refuse_steep_pixel_filters(scene.camera.filter);
}

void refuse_steep_pixel_filters(const FilterSpec& spec) {
  const std::string hybrid = "; the hybrid estimator (primary edges for the pixel integral) takes any filter";
  if (spec.type == FilterType::kBox)
    throw Unsupported(
        "reparam: the box pixel filter jumps at its border, which the reparameterized pixel "
        "integral (a ratio of filter values) cannot follow: use a tent or gaussian filter" +
        hybrid);
  const double slope = PixelFilter(spec).border_slope();
  if (slope <= kMaxFilterBorderSlope) return;
  char why[160];
  std::snprintf(why, sizeof why, "falls to zero too steeply at its radius (border slope %.3g, at most %g)",
                slope, kMaxFilterBorderSlope);
  std::string fix;
  if (spec.type == FilterType::kTent) {
    fix = "a radius of at least 1";
  } else {  // the smallest radius for this stddev, by bisection (the slope falls as the radius grows)
    double lo = spec.radius, hi = 16;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (PixelFilter(FilterSpec{FilterType::kGaussian, mid, spec.stddev}).border_slope() > kMaxFilterBorderSlope
           ? lo
           : hi) = mid;
    }
    char radius[64];
    std::snprintf(radius, sizeof radius, "a radius of at least %.3g", std::ceil(hi * 1000) / 1000);
    fix = radius;
  }
  throw Unsupported("reparam: the pixel filter " + spec.describe() + " " + why +
                    ": its weight's derivative " + "then has a heavy tail; use " + fix + hybrid);
}

Estimate ReparamEstimator::run(const EstimateRequest& r) const { return run_reparam(r, r.options.reparam); }

Estimate run_reparam(const EstimateRequest& r, const ReparamOptions& opt, const Accel* shared_accel) {
  if (opt.aux_rays < 1 || opt.aux_rays > kMaxAuxRays)
    throw std::runtime_error("--aux-rays must be between 1 and " + std::to_string(kMaxAuxRays));
  if (opt.emitter_search_rays < 0 || opt.emitter_search_rays > kMaxEmitterSearchRays)
    throw std::runtime_error("--emitter-search-rays must be between 0 and " +
                             std::to_string(kMaxEmitterSearchRays));
  if (opt.light_search_rays < 0 || opt.light_search_rays > kMaxEmitterSearchRays)
    throw std::runtime_error("--light-search-rays must be between 0 and " +
                             std::to_string(kMaxEmitterSearchRays));
  if (!(opt.kappa >= 1)) throw std::runtime_error("--kappa must be at least 1");
  const Scene& scene = *r.scene;
  std::unique_ptr<Accel> own_accel;
  if (!shared_accel) own_accel = std::make_unique<Accel>(scene);
  const Accel& accel = shared_accel ? *shared_accel : *own_accel;
  const PixelFilter filter(scene.camera.filter);
  const SceneState<double> state0 = lift<double>(scene);
  const char* label = opt.pixel ? "reparam " : "reparam (no pixel) ";
  if (r.adjoint)
    // Reverse: a reparameterized sample's rotations mix the partials of every triangle its auxiliary rays
    // met, which Sparse would carry through every later operation (core/reverse_scalar.h).
    return with_adjoint_pass<Reverse>(
        scene, r.params, *r.adjoint, r.tiles, label,
        [&](const auto& state, const AdjointTarget& target, const TileOptions& tiles) {
          const ReparamTracer<Reverse> tracer(scene, state, state0, accel, filter, opt,
                                              correction_for(opt.kappa));
          return estimate_from_adjoint(render_samples<Reverse>(
                                           scene, r.spp, tiles,
                                           [&](int x, int y, uint64_t pixel, int s, uint64_t& rays) {
                                             return tracer.sample_pixel(x, y, r.seed, pixel, s, rays);
                                           },
                                           &target),
                                       r.params.size());
        });
  Estimate e = estimate_for(r.params.size());
  for_each_seeded_pass(
      scene, r.params, r.tiles, label,
      [&](const auto& state, const ParamPass& pass, const TileOptions& tiles) {
        using T = typename std::decay_t<decltype(state)>::Scalar;
        const ReparamTracer<T> tracer(scene, state, state0, accel, filter, opt, correction_for(opt.kappa));
        add_pass(e,
                 render_samples<T>(scene, r.spp, tiles,
                                   [&](int x, int y, uint64_t pixel, int s, uint64_t& rays) {
                                     return tracer.sample_pixel(x, y, r.seed, pixel, s, rays);
                                   }),
                 pass.first, pass.count);
      });
  return e;
}

}  // namespace vg
