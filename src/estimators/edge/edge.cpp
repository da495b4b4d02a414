#include "estimators/edge/edge.h"

#include <tbb/parallel_invoke.h>

#include <memory>
#include <optional>

#include "estimators/edge/edge_set.h"
#include "estimators/edge/edge_tree.h"
#include "estimators/edge/primary_edges.h"
#include "estimators/edge/secondary_edges.h"
#include "estimators/param_passes.h"
#include "render/render_image.h"

namespace vg {

void EdgeEstimator::check_supported(const Scene& scene, std::span<const Parameter> params) const {
  refuse_point_lights(scene, "edge", "edge sampling's boundary terms need emitters of finite extent");
}

Estimate EdgeEstimator::run(const EstimateRequest& r) const {
  const Scene& scene = *r.scene;
  const EdgeOptions& opt = r.options.edge;
  Accel accel(scene);
  // The boundary passes' set-up, for every parameter pass: the edge set (over every mesh, so that the
  // samples do not depend on which parameters are asked for), the hierarchy, the scene at θ₀.
  std::optional<EdgeSet> set;
  SceneState<double> state0;
  std::unique_ptr<EdgeTree> tree;  // built once per run (the scene at θ₀), shared by every path vertex
  auto set_up = [&] {
    if (set) return;
    set = extract_edges(scene);  // refuses non-manifold meshes by name
    state0 = lift<double>(scene);
    if (opt.secondary && opt.hierarchy) tree = std::make_unique<EdgeTree>(scene, *set);
  };
  const int primary_spp = opt.primary_spp > 0 ? opt.primary_spp : r.spp;
  const int secondary_spp = opt.secondary_spp > 0 ? opt.secondary_spp : r.spp;
  if (r.adjoint)  // the same three terms, each contracted with the adjoint as it is computed
    return with_adjoint_pass(
        scene, r.params, *r.adjoint, r.tiles, "edge ",
        [&](const auto& state, const AdjointTarget& target, const TileOptions& tiles) {
          RenderOutput interior;
          RenderStats boundary;
          std::vector<double> boundary_gradient(r.params.size(), 0.0);
          const AdjointSink sink{target, &boundary_gradient};
          // The interior term is naive's path tracer, in Reverse as naive's adjoint (docs/design.md § Adjoint
          // gradients); the boundary terms stay in Sparse: their samples carry few partials each.
          ReverseLeaves leaves;
          const SceneState<Reverse> interior_state = reverse_state_of(state, leaves);
          AdjointTarget interior_target = target;
          interior_target.leaves = &leaves;
          tbb::parallel_invoke(
              [&] {
                const ReverseLeafScope building(leaves);  // this task's thread: what the tracer precomputes
                interior =
                    render_image(scene, interior_state, accel, r.spp, r.seed, tiles, true, &interior_target);
              },
              [&] {
                set_up();
                if (opt.primary)
                  add_primary_boundary(scene, *set, state, state0, accel, primary_spp, r.seed, tiles, {},
                                       boundary, &sink);
              });
          if (opt.secondary)
            add_secondary_boundary(scene, *set, tree.get(), state, state0, accel, secondary_spp, r.seed,
                                   tiles, {}, boundary, &sink);
          Estimate e = estimate_from_adjoint(std::move(interior), r.params.size());
          RenderOutput terms;
          terms.gradient = std::move(boundary_gradient);
          terms.stats = boundary;
          add_adjoint(e, terms);
          return e;
        });
  Estimate e = estimate_for(r.params.size());
  for_each_seeded_pass(
      scene, r.params, r.tiles, "edge interior ",
      [&](const auto& state, const ParamPass& pass, const TileOptions& tiles) {
        // Interior term: the naive estimator, on the same samples naive would use. Beside it: the set-up
        // (serial, 8 % of a one-thread run; the first pass only) and the primary pass, whose splatting is
        // serial where a scene's silhouette lies in a few rows of the image: beside the interior's tiles, the
        // thread left idle picks up tiles instead. The primary term goes to images of its own, added when
        // both are done (the same sum for every thread count). The secondary pass comes after: run beside the
        // interior too, it made glossy edge renders 1.06–1.09× slower on two threads.
        RenderOutput interior;
        std::vector<Image> primary(pass.count, Image(scene.camera.width, scene.camera.height));
        RenderStats boundary;
        tbb::parallel_invoke([&] { interior = render_image(scene, state, accel, r.spp, r.seed, tiles); },
                             [&] {
                               set_up();
                               if (opt.primary)
                                 add_primary_boundary(scene, *set, state, state0, accel, primary_spp, r.seed,
                                                      tiles, std::span<Image>(primary), boundary);
                             });
        for (size_t k = 0; k < pass.count; ++k) interior.derivatives[k] += primary[k];
        if (opt.secondary)
          add_secondary_boundary(scene, *set, tree.get(), state, state0, accel, secondary_spp, r.seed, tiles,
                                 std::span<Image>(interior.derivatives).first(pass.count), boundary);
        interior.stats.add(boundary);
        add_pass(e, std::move(interior), pass.first, pass.count);
      });
  return e;
}

}  // namespace vg
