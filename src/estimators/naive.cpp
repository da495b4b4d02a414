#include "estimators/naive.h"

#include "render/render_image.h"

namespace vg {

Estimate NaiveEstimator::run(const EstimateRequest& r) const {
  const Scene& scene = *r.scene;
  // θ is the dual variable: every quantity the parameter moves carries its tangent at θ₀ = 0.
  SceneState<Dual> state = scene_state_at<Dual>(scene, r.param, Dual(0.0, 0));
  Accel accel(scene);
  TileOptions tiles = r.tiles;
  tiles.label = "naive " + r.param->name;
  RenderOutput out = render_image(scene, state, accel, r.spp, r.seed, tiles);
  return estimate_from(std::move(out));
}

}  // namespace vg
