#include "estimators/primal_only.h"

#include "render/render_image.h"

namespace vg {

Estimate PrimalOnlyEstimator::run(const EstimateRequest& r) const {
  const Scene& scene = *r.scene;
  SceneState<double> state = lift<double>(scene);
  Accel accel(scene);
  TileOptions tiles = r.tiles;
  tiles.label = "render primal";
  RenderOutput out = render_image(scene, state, accel, r.spp, r.seed, tiles);
  return estimate_from(std::move(out));
}

}  // namespace vg
