#include "cli/cli_common.h"

#include <filesystem>
#include <regex>
#include <stdexcept>

#include "scene/scene_loader.h"

namespace vg::cli {

void add_common_options(CLI::App& cmd, CommonOptions& o, const std::string& default_out) {
  cmd.add_option("scene", o.scene_path, "scene file (JSON)")->required();
  cmd.add_option("--spp", o.spp, "samples per pixel (default: the scene's render.spp)")
      ->check(CLI::Range(1, 1 << 20));
  cmd.add_option("--seed", o.seed, "random seed (runs of compare use seed, seed+1, ...)");
  cmd.add_option("--size", o.size, "image size WxH (default: the scene's camera.size)");
  cmd.add_option("--threads", o.threads,
                 "threads for the whole render, BVH build included (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd.add_option("--fd-eps", o.fd_eps, "finite-difference step h, in the parameter's unit (default 1e-3)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--aux-rays", o.reparam.aux_rays, "reparam: auxiliary rays per integral (default 4)")
      ->check(CLI::Range(1, 8));
  cmd.add_option("--kappa", o.reparam.kappa,
                 "reparam: vMF concentration of the convolution kernel (default 1000)")
      ->check(CLI::Range(1.0, 1e7));
  cmd.add_option("--roughness-threshold", o.reparam.roughness_threshold,
                 "reparam: microfacet alpha above which BSDF integrals are convolved (default 0.15)")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_flag("--no-cv", o.no_cv, "reparam: no path-pair control variates");
  cmd.add_flag("--no-light-border", o.no_light_border,
               "reparam: no term for the border of uniform planar lights, which rotated light samples cross");
  cmd.add_flag("--no-convolution", o.no_convolution,
               "reparam: no spherical convolution of large-support lobes");
  cmd.add_flag(
      "--grazing-occluder", o.reparam.grazing_emitter_occluder,
      "reparam: emitter integrals follow the occluder hit most nearly tangent to its shadow ray (the "
      "one nearest the silhouette) instead of the mean of the hits");
  cmd.add_flag("--emitter-convolution", o.reparam.emitter_convolution,
               "reparam: convolve each light sample with a Gaussian over the emitter (width from --kappa) so "
               "that its rotation follows the occluder's outline near it: removes the bias of wide lights' "
               "shadows, adds variance (rectangle emitters; others are left as they are)");
  cmd.add_option("--emitter-search-rays", o.reparam.emitter_search_rays,
                 "reparam, with emitter convolution: shadow rays on a ring around each outer light sample "
                 "that only look for occluders (default 6)")
      ->check(CLI::Range(0, 16));
  cmd.add_option("--edge-spp", o.edge.primary_spp, "edge: primary edge samples per pixel (default: --spp)")
      ->check(CLI::Range(1, 1 << 20));
  cmd.add_flag("--no-primary-edges", o.no_primary_edges, "edge: no primary boundary term");
  cmd.add_option("--edge-secondary-spp", o.edge.secondary_spp,
                 "edge: secondary-edge paths per pixel (default: --spp)")
      ->check(CLI::Range(1, 1 << 20));
  cmd.add_flag("--no-secondary-edges", o.no_secondary_edges, "edge: no secondary boundary term");
  cmd.add_flag("--edge-linear-scan", o.edge_linear_scan,
               "edge: pick secondary edges by a linear scan over all edges (exact arc-length pdf, cost grows "
               "with the edge count) instead of the edge hierarchy");
  cmd.add_flag("--quiet", o.quiet, "no progress on stderr");
  o.out = default_out;
  cmd.add_option("--out", o.out, "output folder")->capture_default_str();
}

void apply_size(Scene& scene, const std::string& size) {
  if (size.empty()) return;
  std::smatch m;
  if (!std::regex_match(size, m, std::regex(R"((\d{1,5})x(\d{1,5}))")))
    throw std::runtime_error("--size: expected WxH, e.g. 64x64, got '" + size + "'");
  int w = std::stoi(m[1]), h = std::stoi(m[2]);
  if (w < 1 || h < 1 || w > 8192 || h > 8192)
    throw std::runtime_error("--size: width and height must be between 1 and 8192, got '" + size + "'");
  scene.camera.width = w, scene.camera.height = h;
}

Scene prepare_scene(const CommonOptions& o) {
  Scene scene = load_scene(o.scene_path);
  apply_size(scene, o.size);
  return scene;
}

int effective_spp(const CommonOptions& o, const Scene& scene) { return o.spp > 0 ? o.spp : scene.render.spp; }

EstimatorOptions estimator_options(const CommonOptions& o) {
  EstimatorOptions e;
  e.fd_eps = o.fd_eps;
  e.reparam = o.reparam;
  e.reparam.control_variates = !o.no_cv;
  e.reparam.light_border = !o.no_light_border;
  e.reparam.convolution = !o.no_convolution;
  e.edge = o.edge;
  e.edge.primary = !o.no_primary_edges;
  e.edge.secondary = !o.no_secondary_edges;
  e.edge.hierarchy = !o.edge_linear_scan;
  return e;
}

TileOptions tile_options(const CommonOptions& o) {
  TileOptions t;
  t.threads = o.threads;
  t.progress = !o.quiet;
  return t;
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

void make_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create output folder (" + ec.message() + ")");
}

}  // namespace vg::cli
