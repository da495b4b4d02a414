// visgrad render SCENE [--estimator NAME] [--param P] ...: primal image and one gradient image.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "core/atomic_file.h"
#include "scene/parameters.h"

namespace vg::cli {

namespace {

struct RenderOptions {
  CommonOptions common;
  std::string estimator;
  std::string param;
};

void run_render(const RenderOptions& o) {
  // Check every input before anything is written.
  Scene scene = prepare_scene(o.common);
  const std::string est_name = !o.estimator.empty() ? o.estimator : (o.param.empty() ? "none" : "naive");
  const Estimator& est = find_estimator(est_name);
  Parameter param;
  const bool has_param = !o.param.empty();
  if (has_param) param = find_parameter(scene, o.param);
  if (est.differentiates() && !has_param)
    throw std::runtime_error("estimator '" + est_name + "' needs --param (see 'visgrad params " +
                             o.common.scene_path + "')");
  if (!est.differentiates() && has_param)
    throw std::runtime_error("estimator 'none' renders no gradient: drop --param or choose an estimator");
  est.check_supported(scene, has_param ? &param : nullptr);
  print_warnings(est, scene);

  EstimateRequest req;
  req.scene = &scene;
  req.param = has_param ? &param : nullptr;
  req.spp = effective_spp(o.common, scene);
  req.seed = o.common.seed;
  req.tiles = tile_options(o.common);
  req.options = estimator_options(o.common);
  Estimate e = run_estimator(est, req);

  make_output_dir(o.common.out);
  namespace fs = std::filesystem;
  const fs::path dir(o.common.out);
  write_exr(e.primal, (dir / "primal.exr").string());
  write_png_radiance(e.primal, (dir / "primal.png").string());
  if (!e.gradient.empty()) {
    write_exr(e.gradient, (dir / "grad.exr").string());
    write_png_gradient(e.gradient, (dir / "grad.png").string());
  }
  nlohmann::json run = {{"scene", o.common.scene_path},
                        {"estimator", est_name},
                        {"param", has_param ? nlohmann::json(param.name) : nlohmann::json(nullptr)},
                        {"spp", req.spp},
                        {"seed", req.seed},
                        {"size", {scene.camera.width, scene.camera.height}},
                        {"max_depth", scene.render.max_depth},
                        {"threads", o.common.threads},
                        {"fd_eps", o.common.fd_eps},
                        {"time_s", e.time_s},
                        {"rays", e.rays},
                        {"rays_per_s", e.time_s > 0 ? double(e.rays) / e.time_s : 0.0},
                        {"peak_rss_mb", peak_rss_mb()},
                        {"nonfinite", e.nonfinite}};
  write_text_file((dir / "run.json").string(), run.dump(2) + "\n");
  if (!o.common.quiet)
    std::fprintf(stderr, "%s: %.3f s, %.3g rays/s, %llu non-finite, wrote %s\n", est_name.c_str(), e.time_s,
                 e.time_s > 0 ? double(e.rays) / e.time_s : 0.0, (unsigned long long)e.nonfinite,
                 o.common.out.c_str());
}

}  // namespace

void add_render_command(CLI::App& app) {
  static RenderOptions o;
  auto* cmd = app.add_subcommand("render", "render the primal image and, with --param, one gradient image");
  add_common_options(*cmd, o.common, "results/render");
  cmd->add_option("--estimator", o.estimator,
                  "gradient estimator (see 'visgrad estimators'; default naive with --param, else none)");
  cmd->add_option("--param", o.param, "parameter to differentiate (see 'visgrad params SCENE')");
  cmd->callback([] { run_render(o); });
}

}  // namespace vg::cli
