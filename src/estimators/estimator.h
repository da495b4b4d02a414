#pragma once
// The estimator interface: one call renders the primal image and (for differentiating estimators) the
// gradient image of one parameter. Runtime polymorphism here, templates in the hot loop (docs/design.md §
// Estimators).
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/parallel_tiles.h"
#include "estimators/edge/edge_options.h"
#include "estimators/reparam/reparam_options.h"
#include "render/render_image.h"
#include "scene/parameters.h"

namespace vg {

/// Options shared by every estimator; each reads the ones it understands.
struct EstimatorOptions {
  double fd_eps = 1e-3;  ///< fd step, in the parameter's unit (scene units, degrees, ...)
  ReparamOptions reparam;
  EdgeOptions edge;
};

struct EstimateRequest {
  const Scene* scene = nullptr;
  std::vector<Parameter> params;  ///< the parameters to differentiate; empty: primal only
  int spp = 16;
  uint64_t seed = 0;
  TileOptions tiles;
  EstimatorOptions options;
  /// The adjoint request (docs/design.md § Adjoint gradients): with A = ∂L/∂I (the camera's size, RGB) given,
  /// run returns g_k = Σ_pixels A · ∂I/∂θ_k for every parameter (Estimate::adjoint_gradient) from one pass
  /// of each of its terms (fd: two renders per parameter), and no gradient images.
  const Image* adjoint = nullptr;
};

struct Estimate {
  Image primal;
  std::vector<Image> gradients;  ///< d(pixel)/dθ_k, RGB, one per requested parameter (none for an adjoint)
  /// An adjoint request's Σ_pixels A · d(pixel)/dθ_k, one per requested parameter.
  std::vector<double> adjoint_gradient;
  uint64_t rays = 0;
  /// Samples dropped from parameter k's gradient as non-finite (samples whose value was not finite count
  /// for every parameter); without parameters, one entry: the primal's.
  std::vector<uint64_t> nonfinite;
  double time_s = 0;  ///< wall time of run(), filled by run_estimator()

  /// The first parameter's gradient (a one-parameter request's).
  const Image& gradient() const { return gradients.at(0); }
  /// Σ of nonfinite over the parameters.
  uint64_t nonfinite_total() const;
};

/// An input out of an estimator's scope (a point light for the boundary methods): a clean refusal, which
/// experiments may record as an outcome (compare --record-refusals), unlike other errors.
struct Unsupported : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  /// Whether it produces a gradient (false for `none`).
  virtual bool differentiates() const { return true; }
  /// Throws Unsupported with a clear message naming the object when the scene or a parameter is out of
  /// its scope.
  virtual void check_supported(const Scene& scene, std::span<const Parameter> params) const {}
  /// What the estimator takes but does poorly on this scene, one line each (the CLI prints them on stderr).
  virtual std::vector<std::string> warnings(const Scene& scene) const { return {}; }
  /// The same about options that the scene makes do nothing (reparam's emitter convolution with a light
  /// that is not a rectangle), so that a result is not read as the option's.
  virtual std::vector<std::string> option_warnings(const Scene& scene,
                                                   const EstimatorOptions& options) const {
    return {};
  }
  virtual Estimate run(const EstimateRequest& request) const = 0;
};

/// Throws Unsupported("<estimator>: emitter 'X' is a point light; <why>") for the scene's first point light.
void refuse_point_lights(const Scene& scene, const std::string& estimator, const std::string& why);

/// "<estimator>: emitter 'X' is a uniform area light…" for what goes wrong with each uniform area light:
/// where the scene has a surface to shadow, the reparameterized emitter integrals follow occluders and the
/// light's hard border breaks their smooth-emitter assumption; for reparam, where a vertex of the light is in
/// the frame, the pixel integral's faults on an outline seen directly.
std::vector<std::string> uniform_area_light_warnings(const Scene& scene, const std::string& estimator);

/// The Estimate of params[first, first + count) from one pass that carried their derivatives as components
/// 0 … count − 1 (render_image's output), added into e: the primal from the first pass, the gradients and
/// non-finite counts of those parameters, the rays. e.gradients and e.nonfinite must be sized to the
/// whole request.
void add_pass(Estimate& e, RenderOutput&& out, size_t first, size_t count);
/// An empty Estimate for k parameters: k gradient slots, k non-finite counts (one without parameters).
Estimate estimate_for(size_t k);
/// The Estimate of an adjoint pass over k parameters (render_image's output with T = Sparse): the primal,
/// the gradient, the non-finite counts, the rays.
Estimate estimate_from_adjoint(RenderOutput&& out, size_t k);
/// Adds an adjoint pass's gradient, non-finite counts and rays into e (a boundary term onto an interior one).
void add_adjoint(Estimate& e, const RenderOutput& out);
/// Throws std::runtime_error naming what is wrong ("<what> is 8x16 but the scene's image is 16x16", "<what>
/// has a non-finite value at pixel (x, y)") when `image` cannot stand beside scene's image: an adjoint, a
/// target.
void check_scene_image(const Scene& scene, const Image& image, const std::string& what);
/// check_scene_image for an adjoint ("the adjoint").
void check_adjoint(const Scene& scene, const Image& adjoint);

/// Every estimator, in a fixed order (the explicit registry).
const std::vector<std::unique_ptr<Estimator>>& estimator_registry();
/// The estimator with this name; throws std::runtime_error listing the known names if absent.
const Estimator& find_estimator(const std::string& name);
/// The estimator's warnings about this scene on stderr, "visgrad: warning: …", one line each (even when
/// progress is off: they say what a result will not mean).
void print_warnings(const Estimator& estimator, const Scene& scene, const EstimatorOptions& options);

/// The estimator a render uses: `name`, or (empty) naive with parameters and none without. Throws when a
/// gradient estimator gets no parameters or `none` gets some, naming the option (`param_word`) and where to
/// list them (`list_hint`).
const Estimator& render_estimator(const std::string& name, bool has_params, const std::string& param_word,
                                  const std::string& list_hint);
/// The gradient of the L2 loss against `target` (the camera's size; std::runtime_error naming what is wrong
/// otherwise) for request's parameters: renders the primal with the path tracer (request's spp and seed),
/// forms the loss's adjoint, and runs the estimator's adjoint pass with it (whose time is time_s).
struct LossGradient {
  Estimate estimate;
  double loss = 0;
  double primal_time_s = 0;  ///< the primal render's
};
LossGradient run_loss_gradient(const Estimator& estimator, EstimateRequest request, const Image& target);
/// check_supported, then run, timing the call.
Estimate run_estimator(const Estimator& estimator, const EstimateRequest& request);

}  // namespace vg
