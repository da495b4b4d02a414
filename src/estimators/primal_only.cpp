#include "estimators/primal_only.h"

#include "render/render_image.h"

namespace vg {

Estimate PrimalOnlyEstimator::run(const EstimateRequest& r) const {
  const Scene& scene = *r.scene;
  SceneState<double> state = lift<double>(scene);
  Accel accel(scene);
  TileOptions tiles = r.tiles;
  tiles.label = "render primal";
  Estimate e = estimate_for(0);
  add_pass(e, render_image(scene, state, accel, r.spp, r.seed, tiles), 0, 0);
  return e;
}

}  // namespace vg
