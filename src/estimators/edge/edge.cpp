#include "estimators/edge/edge.h"

#include <tbb/parallel_invoke.h>

#include <memory>
#include <optional>

#include "estimators/edge/edge_set.h"
#include "estimators/edge/edge_tree.h"
#include "estimators/edge/primary_edges.h"
#include "estimators/edge/secondary_edges.h"
#include "render/render_image.h"

namespace vg {

void EdgeEstimator::check_supported(const Scene& scene, const Parameter* param) const {
  refuse_point_lights(scene, "edge", "edge sampling's boundary terms need emitters of finite extent");
}

Estimate EdgeEstimator::run(const EstimateRequest& r) const {
  const Scene& scene = *r.scene;
  const EdgeOptions& opt = r.options.edge;
  SceneState<Dual> state = scene_state_at<Dual>(scene, r.param, Dual(0.0, 0));
  Accel accel(scene);
  TileOptions tiles = r.tiles;
  tiles.label = "edge interior " + r.param->name;
  // Interior term: the naive estimator, on the same samples naive would use. Beside it: the boundary passes'
  // set-up (edge set, hierarchy, the scene at θ₀; serial, 8 % of a one-thread run) and the primary pass,
  // whose splatting is serial where a scene's silhouette lies in a few rows of the image: beside the
  // interior's tiles, the thread left idle picks up tiles instead. The primary term goes to an image of its
  // own, added when both are done (the same sum for every thread count). The secondary pass comes after:
  // run beside the interior too, it made glossy edge renders 1.06–1.09× slower on two threads.
  RenderOutput interior;
  std::optional<EdgeSet> set;
  SceneState<double> state0;
  std::unique_ptr<EdgeTree> tree;  // built once per run (the scene at θ₀), shared by every path vertex
  Image primary(scene.camera.width, scene.camera.height);
  BoundaryStats stats;
  tbb::parallel_invoke([&] { interior = render_image(scene, state, accel, r.spp, r.seed, tiles); },
                       [&] {
                         set = extract_edges(scene);  // refuses non-manifold meshes by name
                         state0 = lift<double>(scene);
                         if (opt.secondary && opt.hierarchy) tree = std::make_unique<EdgeTree>(scene, *set);
                         if (opt.primary)
                           add_primary_boundary(scene, *set, state, state0, accel,
                                                opt.primary_spp > 0 ? opt.primary_spp : r.spp, r.seed, tiles,
                                                primary, stats);
                       });
  Estimate e = estimate_from(std::move(interior));
  e.gradient += primary;
  if (opt.secondary) {
    add_secondary_boundary(scene, *set, tree.get(), state, state0, accel,
                           opt.secondary_spp > 0 ? opt.secondary_spp : r.spp, r.seed, tiles, e.gradient,
                           stats);
  }
  e.rays += stats.rays;
  e.nonfinite += stats.nonfinite;
  return e;
}

}  // namespace vg
