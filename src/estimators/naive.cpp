#include "estimators/naive.h"

#include "estimators/param_passes.h"
#include "render/render_image.h"

namespace vg {

Estimate NaiveEstimator::run(const EstimateRequest& r) const {
  const Scene& scene = *r.scene;
  Accel accel(scene);
  Estimate e = estimate_for(r.params.size());
  // Each pass carries up to its width of the parameters as dual variables: every quantity one of them moves
  // carries that tangent at θ₀ = 0, in its own derivative component.
  for_each_seeded_pass(scene, r.params, r.tiles, "naive ",
                       [&](const auto& state, const ParamPass& pass, const TileOptions& tiles) {
                         add_pass(e, render_image(scene, state, accel, r.spp, r.seed, tiles), pass.first,
                                  pass.count);
                       });
  return e;
}

}  // namespace vg
