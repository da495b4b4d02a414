#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "estimators/edge/edge.h"
#include "estimators/estimator.h"
#include "estimators/fd.h"
#include "estimators/hybrid.h"
#include "estimators/naive.h"
#include "estimators/primal_only.h"
#include "estimators/reparam/reparam.h"
#include "render/adjoint.h"
#include "render/camera.h"

namespace vg {

void print_warnings(const Estimator& estimator, const Scene& scene, const EstimatorOptions& options) {
  for (const std::string& w : estimator.warnings(scene))
    std::fprintf(stderr, "visgrad: warning: %s\n", w.c_str());
  for (const std::string& w : estimator.option_warnings(scene, options))
    std::fprintf(stderr, "visgrad: warning: %s\n", w.c_str());
}

const std::vector<std::unique_ptr<Estimator>>& estimator_registry() {
  static const std::vector<std::unique_ptr<Estimator>> registry = [] {
    std::vector<std::unique_ptr<Estimator>> r;
    r.push_back(std::make_unique<PrimalOnlyEstimator>());
    r.push_back(std::make_unique<NaiveEstimator>());
    r.push_back(std::make_unique<FiniteDifferenceEstimator>());
    r.push_back(std::make_unique<ReparamEstimator>());
    r.push_back(std::make_unique<EdgeEstimator>());
    r.push_back(std::make_unique<HybridEstimator>());
    return r;
  }();
  return registry;
}

const Estimator& find_estimator(const std::string& name) {
  std::string known;
  for (const auto& e : estimator_registry()) {
    if (e->name() == name) return *e;
    known += (known.empty() ? "" : ", ") + e->name();
  }
  throw std::runtime_error("unknown estimator '" + name + "' (known: " + known + ")");
}

const Estimator& render_estimator(const std::string& name, bool has_params, const std::string& param_word,
                                  const std::string& list_hint) {
  const std::string chosen = !name.empty() ? name : (has_params ? "naive" : "none");
  const Estimator& est = find_estimator(chosen);
  if (est.differentiates() && !has_params)
    throw std::runtime_error("estimator '" + chosen + "' needs " + param_word + " (see " + list_hint + ")");
  if (!est.differentiates() && has_params)
    throw std::runtime_error("estimator 'none' renders no gradient: drop " + param_word +
                             " or choose an estimator");
  return est;
}

void refuse_point_lights(const Scene& scene, const std::string& estimator, const std::string& why) {
  for (const auto& e : scene.emitters)
    if (e.is_delta()) throw Unsupported(estimator + ": emitter '" + e.name + "' is a point light; " + why);
}

namespace {

// Whether any vertex of mesh m lies in front of the camera and inside the frame (occlusion aside).
bool in_view(const Scene& scene, const CameraState<double>& camera, int m) {
  for (const Vec3d& p : scene.meshes[m].positions) {
    double fx, fy, cos_theta;
    if (film_position(camera, scene.camera, p - camera.origin, fx, fy, cos_theta) && fx >= 0 &&
        fx <= scene.camera.width && fy >= 0 && fy <= scene.camera.height)
      return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> uniform_area_light_warnings(const Scene& scene, const std::string& estimator) {
  std::vector<std::string> out;
  bool reflects = false;  // a surface that can show a light's shadow
  for (const Mesh& m : scene.meshes) reflects |= m.material >= 0;
  const CameraState<double> camera = camera_basis(scene.camera);
  for (const auto& e : scene.emitters) {
    if (e.type != EmitterType::kArea) continue;
    const std::string light = estimator + ": emitter '" + e.name + "' is a uniform area light";
    // What goes wrong depends on where its hard border shows: in the shadows it casts, or seen directly.
    if (reflects)
      out.push_back(
          light +
          ": reparameterization assumes emitters that fade to zero at their border (paper §6); an "
          "extra term for the border (--no-light-border drops it) and shadow rays that search for "
          "occluders (--light-search-rays) recover planar lights' shadows, a small sphere light's to "
          "about 0.93 (results/README.md § stability); smooth_area, or the edge estimator, avoids "
          "it");
    if (estimator == "reparam" && in_view(scene, camera, e.mesh))
      out.push_back(light +
                    " in view: where its outline is seen directly, reparam's pixel integral puts zero-mean "
                    "noise on outline edges that slide along themselves (results/README.md § stability); "
                    "hybrid (primary edge sampling) or edge avoid it");
  }
  return out;
}

uint64_t Estimate::nonfinite_total() const {
  uint64_t n = 0;
  for (uint64_t v : nonfinite) n += v;
  return n;
}

Estimate estimate_for(size_t k) {
  Estimate e;
  e.gradients.resize(k);
  e.nonfinite.assign(std::max<size_t>(k, 1), 0);
  return e;
}

Estimate estimate_from_adjoint(RenderOutput&& out, size_t k) {
  Estimate e = estimate_for(0);
  e.nonfinite.assign(std::max<size_t>(k, 1), 0);
  e.adjoint_gradient.assign(k, 0.0);
  e.primal = std::move(out.primal);
  if (k == 0) e.nonfinite[0] = out.stats.nonfinite;
  add_adjoint(e, out);
  return e;
}

void add_adjoint(Estimate& e, const RenderOutput& out) {
  for (size_t k = 0; k < e.adjoint_gradient.size(); ++k) {
    if (k < out.gradient.size()) e.adjoint_gradient[k] += out.gradient[k];
    e.nonfinite[k] += out.stats.nonfinite_of(int(k));
  }
  e.rays += out.stats.rays;
}

void check_scene_image(const Scene& scene, const Image& image, const std::string& what) {
  if (image.width() != scene.camera.width || image.height() != scene.camera.height)
    throw std::runtime_error(what + " is " + std::to_string(image.width()) + "x" +
                             std::to_string(image.height()) + " but the scene's image is " +
                             std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height));
  const std::vector<double>& v = image.values();
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw std::runtime_error(what + " has a non-finite value at pixel (" +
                               std::to_string(i / 3 % image.width()) + ", " +
                               std::to_string(i / 3 / image.width()) + ")");
}

void check_adjoint(const Scene& scene, const Image& adjoint) {
  check_scene_image(scene, adjoint, "the adjoint");
}

void add_pass(Estimate& e, RenderOutput&& out, size_t first, size_t count) {
  if (e.primal.empty()) e.primal = std::move(out.primal);
  for (size_t k = 0; k < count; ++k) {
    e.gradients[first + k] = std::move(out.derivatives[k]);
    e.nonfinite[first + k] += out.stats.nonfinite_of(int(k));
  }
  if (count == 0) e.nonfinite[0] += out.stats.nonfinite;
  e.rays += out.stats.rays;
}

Estimate run_estimator(const Estimator& estimator, const EstimateRequest& request) {
  if (estimator.differentiates() && request.params.empty())
    throw std::runtime_error("estimator '" + estimator.name() + "' needs --param");
  estimator.check_supported(*request.scene, request.params);
  if (request.adjoint) check_adjoint(*request.scene, *request.adjoint);
  auto start = std::chrono::steady_clock::now();
  Estimate e;
  with_thread_limit(request.tiles.threads, [&] { e = estimator.run(request); });
  e.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return e;
}

LossGradient run_loss_gradient(const Estimator& estimator, EstimateRequest request, const Image& target) {
  const Scene& scene = *request.scene;
  check_scene_image(scene, target, "the target");
  estimator.check_supported(scene, request.params);
  EstimateRequest primal = request;
  primal.params.clear();
  primal.adjoint = nullptr;
  primal.tiles.label = "primal";
  const Estimate image = run_estimator(find_estimator("none"), primal);
  const L2Loss l2 = l2_loss(image.primal, target);
  request.adjoint = &l2.adjoint;
  return {run_estimator(estimator, request), l2.loss, image.time_s};
}

}  // namespace vg
