#pragma once
// Inverse rendering: fit pose parameters to a target image. Residuals are pixel differences of the plain
// path tracer's image (a fixed seed, so the objective is deterministic); their Jacobian is one gradient
// image per parameter from the chosen estimator, so the solver gets the derivatives that estimator gives
// (naive's miss the boundary term, reparam's and edge's do not).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <string>
#include <vector>

#include "estimators/estimator.h"

namespace vg {

struct FitProblem {
  const Scene* base = nullptr;    ///< the ground truth: every parameter at 0
  std::vector<Parameter> params;  ///< pose parameters (scene_at.h)
  std::vector<double> start;      ///< initial values (poses: offsets from the truth, each non-zero)
  /// Each parameter's typical magnitude, Adam's unit of step; empty: |start_i|.
  std::vector<double> scale;
  /// The parameter error at x; empty: sqrt(mean_i (x_i / start_i)²), for poses whose truth is x = 0.
  std::function<double(const std::vector<double>&)> error;
  /// Extra residuals prior · x added to the objective (a smoothness penalty); none if empty. The reported
  /// loss stays the image term. Sparse: a Laplacian row has five entries, and a 64² map with a 128² texture
  /// would make a dense one gigabytes.
  Eigen::SparseMatrix<double> prior;
  /// The views the residuals are taken in (each the scene's camera replaced, at the scene's size); empty: the
  /// scene's own camera. Images of several views are stacked top to bottom, view 0 first, so the target, the
  /// residuals and each Jacobian column are one tall image.
  std::vector<Camera> views;
  Image target;                       ///< the image to match (views stacked)
  std::string estimator = "reparam";  ///< gives the Jacobian
  int spp = 16;                       ///< per evaluation, primal and each gradient
  uint64_t seed = 0;                  ///< the same at every evaluation (unless fresh_seeds)
  /// Adam: seed + k at iteration k, so that the renders' noise changes from step to step and averages out
  /// instead of being one fixed objective whose minimum fits that noise.
  bool fresh_seeds = false;
  /// Adam: the learning rate falls exponentially to this fraction of itself at the last iteration (1:
  /// constant). A constant rate keeps stepping a fixed distance where the gradient is noise, and the fit
  /// walks off after it came close.
  double rate_decay = 1;
  /// Adam: the rate rises linearly over a fit's first `rate_warmup` steps, step k taking
  /// min(1, (k + 1) / rate_warmup) of it (0: none); a staged fit (fit_stage) warms up every stage but the
  /// first. Adam's first steps rest on a moment estimate of one or two gradients, so bias correction makes
  /// each about a full-rate step in the sign of its gradient, noise or not. A refined stage starts near the
  /// previous one's end, where the gradient is small against its noise: a freshly refined 128² texture, each
  /// texel seen by a few noisy samples, moved every texel by about the rate in a random direction
  /// (fig8_starfish's texture error rose by 0.009–0.017 at the 128² stage's start). The first stage starts
  /// far from the truth, where the gradient is the signal, and a warm-up there cost reparam travel.
  int rate_warmup = 0;
  /// Adam: rate_warmup for the albedo texels only, the shape's controls stepping at the whole rate. A
  /// refined texel is seen by a few noisy samples; a refined displacement control moves silhouettes that
  /// many pixels see, and warming it up too cost reparam and hybrid 0.03–0.04 of fig8_starfish's shape error.
  bool rate_warmup_texels_only = false;
  /// Adam: stop at the first iteration that finds this many seconds of stepping spent (0: no limit but
  /// `iterations`), and let rate_decay run over this time instead of over the iterations, so that estimators
  /// of different cost per step are compared at the same wall time. The observer's time (snapshots) does not
  /// count.
  double time_budget_s = 0;
  /// Adam under a time budget: the steps the budget was planned for (the stage's iterations; 0: the
  /// iteration count fit_adam is given). With equal_travel each step's rate is multiplied by
  /// equal_travel_factor, so that a fit whose steps cost more than the plan's share of the budget takes
  /// longer ones: at the same wall time every estimator can move its parameters as far as the plan, where a
  /// fixed rate per step lets a costlier estimator travel only (its steps) / (the plan's) of that distance.
  int planned_steps = 0;
  bool equal_travel = false;
  /// Scale each render by mean luminance(target) / mean luminance(render) before comparing (paper Fig. 9b:
  /// the light's intensity estimated from the mean luminance): the image is linear in the emitters'
  /// intensity, so this fits the shape whatever intensity the scene gives its lights. The gradient holds the
  /// scale constant, as a re-estimated intensity.
  bool match_mean_luminance = false;
  EstimatorOptions options;
  TileOptions tiles;
};

struct FitIteration {
  int iteration = 0;
  double loss = 0;         ///< mean squared pixel difference
  double param_error = 0;  ///< FitProblem::error: 1 at the start, 0 at the truth
  std::vector<double> x;
  double time_s = 0;  ///< since the fit began
};

struct FitResult {
  std::vector<FitIteration> iterations;
  std::string report;  ///< the solver's one-line summary
};

/// Called after each iteration (iteration 0 is the start), e.g. to write snapshots and progress.
using FitObserver = std::function<void(const FitIteration&, const Scene& at_x)>;

/// A solver run: Levenberg–Marquardt or Adam with their settings bound (the staged fits take one).
using Solver = std::function<FitResult(const FitProblem&, int iterations, const FitObserver&)>;

/// Ceres Levenberg–Marquardt (dense QR) for at most `iterations` iterations.
FitResult fit_levenberg_marquardt(const FitProblem& problem, int iterations, const FitObserver& observe);
/// Adam on ½‖r‖² with per-parameter steps scaled by FitProblem::scale (so that mixed units share one rate);
/// its gradient from the adjoint pass (one per view, whatever the number of parameters).
FitResult fit_adam(const FitProblem& problem, int iterations, double learning_rate,
                   const FitObserver& observe);

/// Ceres' L-BFGS (GradientProblemSolver) on ½‖r‖² (+ the prior), with gradients from the adjoint pass:
/// no Jacobian, so for fits of more parameters than one suits.
FitResult fit_lbfgs(const FitProblem& problem, int iterations, const FitObserver& observe);

/// One stage of a coarse-to-fine fit (heightfield_stages.h, surface_stages.h): solves `stage` and appends its
/// iterations to `all`, numbered and timed on from the last one there; a later stage's iteration 0 (the
/// previous stage's end, already recorded) is not repeated. `observe` sees them so numbered. Returns the
/// stage's own result, numbered from 0. The first stage (`all` empty) is solved without rate_warmup.
FitResult fit_stage(const Solver& solve, const FitProblem& stage, int iterations, FitResult& all,
                    const FitObserver& observe);

/// With a time budget, stage k of a staged fit is given the share iterations[k] / Σ iterations of it
/// (stage.time_budget_s becomes that share) and runs until it is spent; returns the iteration cap to solve
/// with: iterations[k] without a budget, else one the budget reaches first.
int stage_budget(FitProblem& stage, const std::vector<int>& iterations, size_t k);

/// FitProblem::equal_travel's rate factor after `steps` gradients took `elapsed_s` of stepping: the mean
/// seconds of a step over the plan's, time_budget_s / planned_steps.
double equal_travel_factor(double elapsed_s, int steps, double time_budget_s, int planned_steps);

/// ∂(½‖r‖²)/∂x_i at x, r the residual image (without the prior), from one adjoint pass per view: the gradient
/// Adam and L-BFGS step on; Σ_r r · fit_jacobian's column i, to rounding.
std::vector<double> fit_loss_gradient(const FitProblem& problem, const std::vector<double>& x);

/// d(image)/d(x_i) at x for every parameter: the estimator's gradient about scene_at(x), one run each.
std::vector<Image> fit_jacobian(const FitProblem& problem, const std::vector<double>& x);

/// The image the residuals compare (the plain path tracer at `scene`, spp and seed of the problem; the views
/// stacked).
Image render_for_fit(const FitProblem& problem, const Scene& scene);
/// `scene` seen from view k of the problem (the scene itself without views).
Scene scene_in_view(const FitProblem& problem, const Scene& scene, size_t k);
/// Images of the same width one above the other, the first on top.
Image stack_images(const std::vector<Image>& images);
double parameter_error(const FitProblem& problem, const std::vector<double>& x);

}  // namespace vg
