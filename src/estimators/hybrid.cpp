#include "estimators/hybrid.h"

#include <tbb/parallel_invoke.h>

#include <optional>

#include "estimators/edge/edge_set.h"
#include "estimators/edge/primary_edges.h"
#include "estimators/param_passes.h"
#include "estimators/reparam/reparam.h"
#include "render/render_image.h"

namespace vg {

void HybridEstimator::check_supported(const Scene& scene, std::span<const Parameter> params) const {
  refuse_point_lights(scene, "hybrid",
                      "its reparameterized emitter integrals and its edges need emitters of finite extent");
}

Estimate HybridEstimator::run(const EstimateRequest& r) const {
  // Interior term and every non-pixel boundary term: the reparameterized tracer with the camera ray left
  // alone (its derivative is then the plain AD one, as in naive).
  const Scene& scene = *r.scene;
  const Accel accel(scene);  // one BVH for both passes
  ReparamOptions reparam = r.options.reparam;
  reparam.pixel = false;
  const EdgeOptions& opt = r.options.edge;
  // The edge pass's serial set-up is built beside the reparameterized render (as in edge.cpp).
  Estimate e;
  std::optional<SceneState<double>> state0;
  std::optional<EdgeSet> set;
  tbb::parallel_invoke([&] { e = run_reparam(r, reparam, &accel); },
                       [&] {
                         if (!opt.primary) return;
                         set = extract_edges(scene);  // refuses non-manifold meshes by name
                         state0 = lift<double>(scene);
                       });
  // The pixel integral's boundary term, exactly as the edge estimator computes it (same samples for a seed).
  if (!opt.primary) return e;
  const int primary_spp = opt.primary_spp > 0 ? opt.primary_spp : r.spp;
  if (r.adjoint) {
    with_adjoint_pass(scene, r.params, *r.adjoint, r.tiles, "hybrid primary edges ",
                      [&](const auto& state, const AdjointTarget& target, const TileOptions& tiles) {
                        RenderOutput edges;
                        edges.gradient.assign(r.params.size(), 0.0);
                        const AdjointSink sink{target, &edges.gradient};
                        add_primary_boundary(scene, *set, state, *state0, accel, primary_spp, r.seed, tiles,
                                             {}, edges.stats, &sink);
                        add_adjoint(e, edges);
                      });
    return e;
  }
  for_each_seeded_pass(scene, r.params, r.tiles, "hybrid primary edges ",
                       [&](const auto& state, const ParamPass& pass, const TileOptions& tiles) {
                         RenderStats stats;
                         add_primary_boundary(scene, *set, state, *state0, accel, primary_spp, r.seed, tiles,
                                              std::span<Image>(e.gradients).subspan(pass.first, pass.count),
                                              stats);
                         e.rays += stats.rays;
                         for (size_t k = 0; k < pass.count; ++k)
                           e.nonfinite[pass.first + k] += stats.nonfinite_of(int(k));
                       });
  return e;
}

}  // namespace vg
