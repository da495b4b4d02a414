#include "estimators/reparam/reparam.h"

#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "estimators/reparam/reparam_tracer.h"
#include "render/render_image.h"

namespace vg {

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

void ReparamEstimator::check_supported(const Scene& scene, const Parameter* param) const {
  refuse_point_lights(scene, "reparam",
                      "reparameterization needs emitters of finite extent (paper §6): use smooth_area or "
                      "vmf_directional");
}

Estimate ReparamEstimator::run(const EstimateRequest& r) const { return run_reparam(r, r.options.reparam); }

Estimate run_reparam(const EstimateRequest& r, const ReparamOptions& opt, const Accel* shared_accel) {
  if (opt.aux_rays < 1 || opt.aux_rays > kMaxAuxRays)
    throw std::runtime_error("--aux-rays must be between 1 and " + std::to_string(kMaxAuxRays));
  if (!(opt.kappa >= 1)) throw std::runtime_error("--kappa must be at least 1");
  const Scene& scene = *r.scene;
  SceneState<Dual> state = scene_state_at<Dual>(scene, r.param, Dual(0.0, 0));
  std::unique_ptr<Accel> own_accel;
  if (!shared_accel) own_accel = std::make_unique<Accel>(scene);
  const Accel& accel = shared_accel ? *shared_accel : *own_accel;
  const PixelFilter filter(scene.camera.filter_stddev, scene.camera.filter_radius);
  const SceneState<double> state0 = lift<double>(scene);
  const ReparamTracer<Dual> tracer(scene, state, state0, accel, filter, opt, correction_for(opt.kappa));
  TileOptions tiles = r.tiles;
  tiles.label = (opt.pixel ? "reparam " : "reparam (no pixel) ") + r.param->name;
  RenderOutput out =
      render_samples<Dual>(scene, r.spp, tiles, [&](int x, int y, uint64_t pixel, int s, uint64_t& rays) {
        return tracer.sample_pixel(x, y, r.seed, pixel, s, rays);
      });
  return estimate_from(std::move(out));
}

}  // namespace vg
