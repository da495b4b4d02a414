#include "estimators/naive.h"

#include "estimators/param_passes.h"
#include "render/render_image.h"

namespace vg {

Estimate NaiveEstimator::run(const EstimateRequest& r) const {
  const Scene& scene = *r.scene;
  Accel accel(scene);
  if (r.adjoint)
    return with_adjoint_pass<Reverse>(
        scene, r.params, *r.adjoint, r.tiles, "naive ",
        [&](const auto& state, const AdjointTarget& target, const TileOptions& tiles) {
          return estimate_from_adjoint(render_image(scene, state, accel, r.spp, r.seed, tiles, true, &target),
                                       r.params.size());
        });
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
