#include "estimators/fd.h"

#include <cstdio>
#include <stdexcept>

#include "render/render_image.h"
#include "scene/coordinate_bound.h"

namespace vg {

Estimate FiniteDifferenceEstimator::run(const EstimateRequest& r) const {
  const Scene& scene = *r.scene;
  const double h = r.options.fd_eps;
  if (!(h > 0)) throw std::runtime_error("--fd-eps must be positive");
  Estimate e = estimate_for(r.adjoint ? 0 : r.params.size());
  if (r.adjoint)
    e.nonfinite.assign(std::max<size_t>(r.params.size(), 1), 0), e.adjoint_gradient.resize(r.params.size());
  // Two exact scenes per parameter, θ₀ ± h, with the same random numbers (common random numbers).
  for (size_t p = 0; p < r.params.size(); ++p) {
    const Parameter& param = r.params[p];
    RenderOutput side[2];
    for (int k = 0; k < 2; ++k) {
      const double theta = k == 0 ? h : -h;
      SceneState<double> state = scene_state_at<double>(scene, &param, theta);
      const std::string beyond = first_untraceable(scene, state);
      if (!beyond.empty()) {
        char eps[32];
        std::snprintf(eps, sizeof eps, "%g", h);
        throw std::runtime_error(std::string("--fd-eps ") + eps + ": " + param.name + " at θ = " +
                                 (k == 0 ? "+h" : "-h") + " moves the scene out of range: " + beyond);
      }
      Accel accel(scene, state.positions);
      TileOptions tiles = r.tiles;
      tiles.label = "fd " + param.name + (k == 0 ? " (+h)" : " (-h)");
      side[k] = render_image(scene, state, accel, r.spp, r.seed, tiles);
    }
    // An adjoint request keeps each image only as long as it takes to contract it (render/adjoint.h).
    Image own;
    Image& g = r.adjoint ? own : e.gradients[p];
    g = Image(scene.camera.width, scene.camera.height);
    const auto &plus = side[0].primal.values(), &minus = side[1].primal.values();
    for (size_t i = 0; i < plus.size(); ++i) g.values()[i] = (plus[i] - minus[i]) / (2 * h);
    if (r.adjoint) e.adjoint_gradient[p] = contract(*r.adjoint, g);
    if (p == 0) {  // the primal: the mean of the first parameter's sides
      e.primal = Image(scene.camera.width, scene.camera.height);
      for (size_t i = 0; i < plus.size(); ++i) e.primal.values()[i] = 0.5 * (plus[i] + minus[i]);
    }
    e.rays += side[0].stats.rays + side[1].stats.rays;
    e.nonfinite[p] = side[0].stats.nonfinite + side[1].stats.nonfinite;
  }
  return e;
}

}  // namespace vg
