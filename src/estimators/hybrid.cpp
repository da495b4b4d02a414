#include "estimators/hybrid.h"

#include "estimators/edge/edge_set.h"
#include "estimators/edge/primary_edges.h"
#include "estimators/reparam/reparam.h"
#include "render/render_image.h"

namespace vg {

void HybridEstimator::check_supported(const Scene& scene, const Parameter* param) const {
  refuse_point_lights(scene, "hybrid",
                      "its reparameterized emitter integrals and its edges need emitters of finite extent");
}

Estimate HybridEstimator::run(const EstimateRequest& r) const {
  // Interior term and every non-pixel boundary term: the reparameterized tracer with the camera ray left
  // alone (its derivative is then the plain AD one, as in naive).
  const Scene& scene = *r.scene;
  const Accel accel(scene, base_positions(scene));  // one BVH for both passes
  ReparamOptions reparam = r.options.reparam;
  reparam.pixel = false;
  Estimate e = run_reparam(r, reparam, &accel);
  // The pixel integral's boundary term, exactly as the edge estimator computes it (same samples for a seed).
  const EdgeOptions& opt = r.options.edge;
  if (!opt.primary) return e;
  const SceneState<Dual> state = scene_state_at<Dual>(scene, r.param, Dual(0.0, 0));
  const SceneState<double> state0 = lift<double>(scene);
  const EdgeSet set = extract_edges(scene);  // refuses non-manifold meshes by name
  TileOptions tiles = r.tiles;
  tiles.label = "hybrid primary edges " + r.param->name;
  BoundaryStats stats;
  add_primary_boundary(scene, set, state, state0, accel, opt.primary_spp > 0 ? opt.primary_spp : r.spp,
                       r.seed, tiles, e.gradient, stats);
  e.rays += stats.rays;
  e.nonfinite += stats.nonfinite;
  return e;
}

}  // namespace vg
