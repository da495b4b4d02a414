#pragma once
// Coarse-to-fine recovery of a displaced, textured object (paper Fig. 8): the shape a displacement map over
// the object's uv (<object>.displace.<i>.<j>) and its albedo a texture (<material>.albedo.<i>.<j>), fitted
// from several views on grids that refine stage by stage, each stage starting from the surface and texture
// the one before ended at.
#include <Eigen/Sparse>
#include <string>
#include <vector>

#include "optimize/fit.h"
#include "scene/parameters.h"

namespace vg {

struct SurfaceStages {
  /// The displaced object and its textured (diffuse) material; no material: the shape alone is fitted (an
  /// object of an untextured material, e.g. a rough conductor whose reflections carry its shape).
  std::string object, material;
  std::vector<int> controls;    ///< displacement grid per stage (n × n nodes)
  std::vector<int> texture;     ///< texture resolution per stage (n × n texels)
  std::vector<int> iterations;  ///< per stage
  /// Weight λ of a Laplacian smoothness penalty on both grids (0: none), added to the objective.
  double smoothness = 0;
  /// Which grids are fitted: both, or one with the other held at the truth (each part measured alone).
  enum class Fitted { kBoth, kShape, kTexture } fitted = Fitted::kBoth;
  bool fits_shape() const { return fitted != Fitted::kTexture; }
  bool fits_texture() const { return fitted != Fitted::kShape; }
  bool textured() const { return !material.empty(); }
  /// Adam's unit of step: of a control (units of the map's scale) and of a texel's albedo.
  double control_step = 0.1, texel_step = 0.02;
  /// The truth: control values on a truth_controls² grid and texel offsets (added to every channel of the
  /// scene's texture value) on a truth_texture² texture, row-major (j · n + i).
  int truth_controls = 0, truth_texture = 0;
  std::vector<double> truth_displace, truth_albedo;
};

/// The scene file with `object`'s displacement map on a controls² grid and `material`'s texture at
/// texture² texels of the file's value: every control and texel offset 0. Throws naming what is missing.
Scene surface_stage_scene(const std::string& scene_path, const SurfaceStages& stages, int controls,
                          int texture);
/// The stage's parameters: the object's displacement controls, then the material's texels, in node order
/// (only the fitted grids' when `fitted_only`).
std::vector<Parameter> surface_parameters(const Scene& stage, const SurfaceStages& stages,
                                          bool fitted_only = false);
/// ½‖P x‖² is the stage's smoothness penalty on its parameters x (surface_parameters' order, `columns` of
/// them): λ × the discrete Laplacian of each fitted grid and 0.1 λ × every value, the texture's rows weighed
/// so that they mean the same penalty of the albedo as a function of uv at every texture resolution. Empty
/// when `smoothness` is 0.
Eigen::SparseMatrix<double> surface_prior(const Scene& stage, const SurfaceStages& stages, size_t columns);
/// The truth scene: the truth grids with the truth values.
Scene surface_truth_scene(const std::string& scene_path, const SurfaceStages& stages);

/// Per vertex of `object` in the truth, whether a view sees it (inside its frame, and the first hit of the
/// ray from the camera to it): what the images can tell, and all the errors below count.
std::vector<char> seen_vertices(const Scene& truth, const std::vector<Camera>& views,
                                const std::string& object);

/// Per vertex of `object` in the truth, whether an area light's centre reaches it directly (unoccluded, at
/// a cosine above 0.1 to its normal): where no light arrives the albedo changes no image, and the texture
/// error leaves those vertices out. Every vertex when the scene has no area light.
std::vector<char> lit_vertices(const Scene& truth, const std::string& object);
/// The vertices of `seen` that are also lit (lit_vertices): those the texture error counts.
std::vector<char> seen_and_lit_vertices(const Scene& truth, const std::string& object,
                                        const std::vector<char>& seen);

/// RMS distance of the seen vertices of `object` in `at` from `truth`, over the same for `start` (1 at the
/// start, 0 at the truth); the three scenes share the object's tessellation.
double surface_shape_error(const Scene& truth, const Scene& start, const Scene& at, const std::string& object,
                           const std::vector<char>& seen);
/// RMS difference of the albedo in `at` from `truth` at the uvs of the seen vertices of `object` (whose
/// material it is), over the same for `start`.
double surface_texture_error(const Scene& truth, const Scene& start, const Scene& at,
                             const std::string& object, const std::vector<char>& seen);

struct SurfaceFit {
  FitResult fit;
  std::vector<int> controls, texture;  ///< per entry of fit.iterations: the stage's grids
  std::vector<double> texture_error;   ///< per entry of fit.iterations (none without a material)
  Scene start, final;                  ///< the first stage's start, and the last stage's end
};
/// Fits the stages one after another with `solve`; `common` gives target, views, estimator, spp, seed and
/// threads. Iterations are numbered across stages and `observe` sees them so numbered.
SurfaceFit fit_surface_stages(const FitProblem& common, const Scene& truth, const std::string& scene_path,
                              const SurfaceStages& stages, const Solver& solve, const FitObserver& observe);

}  // namespace vg
