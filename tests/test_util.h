#pragma once
// Helpers shared by the tests: shipped scenes, small renders, temporary folders, running the CLI.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/image.h"
#include "estimators/estimator.h"
#include "scene/scene_loader.h"

namespace vg::test {

inline std::string scene_path(const std::string& name) {
  return std::string(VISGRAD_SOURCE_DIR) + "/experiments/scenes/" + name;
}

/// A shipped scene at a small size.
inline Scene small_scene(const std::string& name, int size) {
  Scene s = load_scene(scene_path(name));
  s.camera.width = s.camera.height = size;
  return s;
}

inline Estimate estimate(const Scene& scene, const std::string& estimator, const Parameter* param, int spp,
                         uint64_t seed = 0, int threads = 0, double fd_eps = 1e-3) {
  EstimateRequest req;
  req.scene = &scene;
  if (param) req.params = {*param};
  req.spp = spp;
  req.seed = seed;
  req.tiles.threads = threads;
  req.options.fd_eps = fd_eps;
  return run_estimator(find_estimator(estimator), req);
}

/// The same with estimator options (reparam's, edge's) other than the defaults.
inline Estimate estimate(const Scene& scene, const std::string& estimator, const Parameter* param, int spp,
                         uint64_t seed, const EstimatorOptions& options) {
  EstimateRequest req;
  req.scene = &scene;
  if (param) req.params = {*param};
  req.spp = spp;
  req.seed = seed;
  req.options = options;
  return run_estimator(find_estimator(estimator), req);
}

/// Several parameters at once (one request), with estimator options; with `adjoint`, the adjoint request.
inline Estimate estimate(const Scene& scene, const std::string& estimator,
                         const std::vector<Parameter>& params, int spp, uint64_t seed,
                         const EstimatorOptions& options = {}, int threads = 0,
                         const Image* adjoint = nullptr) {
  EstimateRequest req;
  req.scene = &scene;
  req.params = params;
  req.spp = spp;
  req.seed = seed;
  req.tiles.threads = threads;
  req.options = options;
  req.adjoint = adjoint;
  return run_estimator(find_estimator(estimator), req);
}

/// How far two renders of the same samples (primal and gradient images each) are apart: the peaks of the
/// first's primal and gradient, and the largest difference in either image.
struct RenderAgreement {
  double primal_peak = 0, gradient_peak = 0, worst = 0;
};
RenderAgreement render_agreement(const Image& primal_a, const Image& gradient_a, const Image& primal_b,
                                 const Image& gradient_b);

/// An fd reference gradient rendered here (no cache), with the seed the compare command uses.
Image fd_reference_image(const Scene& scene, const Parameter& p, int spp, double eps);

/// Runs `estimator` on every shipped scene at a small size and expects no non-finite sample or pixel.
void expect_finite_on_shipped_scenes(const std::string& estimator);

/// The rows of a CSV file (RFC 4180 quoting: "a, ""b""" is one field), the header included.
std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& file);

/// A fresh empty folder under the system temporary folder.
inline std::filesystem::path fresh_dir(const std::string& name) {
  auto dir =
      std::filesystem::temp_directory_path() / ("visgrad-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

/// Runs the visgrad binary with the given arguments (shell-quoted by the caller).
CommandResult run_visgrad(const std::string& args);

}  // namespace vg::test
