#pragma once
// Coarse-to-fine heightfield recovery (paper Fig. 9b): the scene's heightfield flattened and given a control
// grid, the controls of a stage carried to the next finer one, and the error of a recovered surface.
#include <string>
#include <vector>

#include "core/image.h"
#include "optimize/fit.h"
#include "optimize/optimize_spec.h"
#include "scene/parameters.h"

namespace vg {

/// The scene file with heightfield `object` flat (every height 0) and controls × controls height
/// parameters: the start of a stage. Throws std::runtime_error naming the object if it is not a heightfield.
Scene flat_heightfield_scene(const std::string& scene_path, const std::string& object, int controls);

/// The <object>.height.* parameters of a scene, in node order (j · nx + i).
std::vector<Parameter> height_parameters(const Scene& scene, const std::string& object);

/// Control values of an n × n grid that give the same bilinear surface as `coarse` (m × m), for
/// (n − 1) a multiple of (m − 1): the surface of one stage is where the next begins.
std::vector<double> refine_controls(const std::vector<double>& coarse, int m, int n);

/// RMS distance of `object`'s vertices in `at` from those in `truth`, over the same for `flat`: 1 for the
/// flat start, 0 at the truth. The three scenes share the object's grid.
double surface_error(const Scene& truth, const Scene& flat, const Scene& at, const std::string& object);

/// The object's vertex heights along its up direction, relative to `flat` (an nx × ny image, one channel
/// repeated), for showing a surface beside the truth.
Image height_image(const Scene& flat, const Scene& at, const std::string& object);

/// Fits the stages of `stages` one after another, each from where the one before ended (the first from
/// flat), with `solve` (Levenberg–Marquardt or Adam). `common` gives the target, estimator, spp, seed and
/// threads; its params, start, base and error are set per stage. Iterations are numbered across stages
/// (a stage's start, the previous stage's end, is not repeated) and `observe` sees them so numbered.
struct StagedFit {
  FitResult fit;
  std::vector<int> controls;  ///< the stage's grid size, per entry of fit.iterations
  Scene flat, final;          ///< the last stage's flat start and the surface it ended at
  std::vector<double> grid;   ///< the last stage's control values, all nodes (j · n + i)
};
StagedFit fit_heightfield_stages(const FitProblem& common, const Scene& truth, const std::string& scene_path,
                                 const HeightfieldStages& stages, const Solver& solve,
                                 const FitObserver& observe);

}  // namespace vg
