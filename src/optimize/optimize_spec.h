#pragma once
// An inverse-rendering problem (experiments/optimize/NAME.json): a ground-truth scene, the pose parameters to
// recover and where they start (or a heightfield to recover coarse to fine), how the target is rendered, the
// solver, and the estimators to compare.
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "optimize/surface_stages.h"

namespace vg {

/// A coarse-to-fine heightfield problem: the object starts flat and is fitted on control grids of
/// controls[k] × controls[k] nodes for iterations[k] iterations each, each grid refining the one before.
struct HeightfieldStages {
  std::string object;  ///< empty: a pose problem
  std::vector<int> controls, iterations;
  double height_scale = 0.1;  ///< Adam's unit of step, in object-space height
  /// Keep the rim's controls at the flat start: a known boundary, which removes what one view from above
  /// cannot see (a constant offset of the whole surface, a tilt).
  bool fix_border = true;
  /// Weight λ of a smoothness penalty λ² ∫|∇²h|² over the uv square (0: none), added to the objective.
  double smoothness = 0;
};

struct OptimizeSpec {
  std::string name, description, file, scene;  ///< scene resolved against the spec's folder
  /// The target image (an EXR of the spec's size), resolved against the spec's folder; empty: the scene as
  /// written rendered at target_spp. Either way the scene as written is the truth the parameter error uses.
  std::string target;
  std::vector<std::string> params;  ///< pose problems
  std::vector<double> start;        ///< offsets from the truth (the scene as written), each non-zero
  HeightfieldStages heightfield;    ///< heightfield problems (instead of params and start)
  SurfaceStages surface;            ///< displaced, textured object problems (instead of params and start)
  /// Cameras (the scene format's "camera" objects; their size is the spec's) the residuals of all are stacked
  /// over; empty: the scene's camera. novel_view: a camera the final shape is also rendered from.
  std::vector<nlohmann::json> views;
  nlohmann::json novel_view;
  int width = 32, height = 32, spp = 16, target_spp = 256;
  int iterations = 15;  ///< at most; a heightfield problem: the sum over its stages
  uint64_t seed = 0;
  std::string solver = "levenberg_marquardt";  ///< or "adam", "lbfgs" (both on the adjoint's gradient)
  double learning_rate = 0.05;                 ///< adam: step as a fraction of |start_i|
  bool fresh_seeds = false;                    ///< adam: seed + k at iteration k (FitProblem::fresh_seeds)
  double rate_decay = 1;  ///< adam: the rate's fraction at a stage's last iteration (FitProblem::rate_decay)
  int rate_warmup = 0;    ///< adam: a stage's first steps on a rising rate (FitProblem::rate_warmup)
  bool rate_warmup_texels_only = false;  ///< "rate_warmup_on": "texels" (FitProblem::rate_warmup_texels_only)
  /// adam: seconds of stepping per estimator (0: none), shared among stages as their iterations are
  /// (FitProblem::time_budget_s): estimators compared at the same wall time.
  double time_budget = 0;
  /// adam with a time budget: each step's rate scaled by its cost over the plan's (FitProblem::equal_travel)
  bool equal_travel = false;
  bool match_mean_luminance = false;  ///< the light's intensity from the mean luminance (FitProblem)
  /// The target's brightness relative to the scene's own lights (an image is linear in its emitters'
  /// intensity): a photograph whose light is not known.
  double target_scale = 1;
  std::vector<std::string> estimators;
  /// Estimator options for every fit of the spec (option_table.h, by command-line name without "--"):
  /// numbers, and flags that are on. The command line's add to them and replace a number given in both;
  /// summary.json records the result under the same key, so a summary's settings read back as a spec.
  std::map<std::string, double> option_numbers;
  std::set<std::string> option_flags;
  std::vector<int> snapshots;  ///< iterations whose image is written
  nlohmann::json settings;     ///< the effective spec, for summary.json
};

/// Reads and checks a spec; with quick, its "quick" object's keys replace the top-level ones. Throws
/// std::runtime_error naming the file and key at fault.
OptimizeSpec load_optimize_spec(const std::string& path, bool quick);

}  // namespace vg
