// visgrad render SCENE [--estimator NAME] [--param P,...] ...: primal image and a gradient image per
// parameter.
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
  // The estimator first, then the parameters: the order their errors are reported in.
  const Estimator& est = render_estimator(o.estimator, !o.param.empty(), "--param",
                                          "'visgrad params " + o.common.scene_path + "'");
  std::vector<Parameter> params;
  if (!o.param.empty()) params = find_parameters(scene, o.param);
  const std::string est_name = est.name();
  est.check_supported(scene, params);
  print_warnings(est, scene);

  EstimateRequest req;
  req.scene = &scene;
  req.params = params;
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
  // One parameter: grad.exr / grad.png; several: grad_<param>.exr / .png each.
  nlohmann::json names = nlohmann::json::array(), per_param = nlohmann::json::object();
  for (size_t k = 0; k < params.size(); ++k) {
    const std::string stem = params.size() == 1 ? "grad" : "grad_" + params[k].name;
    write_exr(e.gradients[k], (dir / (stem + ".exr")).string());
    write_png_gradient(e.gradients[k], (dir / (stem + ".png")).string());
    names.push_back(params[k].name);
    per_param[params[k].name] = e.nonfinite[k];
  }
  nlohmann::json run = {
      {"scene", o.common.scene_path},
      {"estimator", est_name},
      {"param", params.size() == 1 ? nlohmann::json(params[0].name) : nlohmann::json(nullptr)},
      {"params", names},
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
      {"nonfinite", e.nonfinite_total()},
      {"nonfinite_per_param", per_param}};
  write_text_file((dir / "run.json").string(), run.dump(2) + "\n");
  if (!o.common.quiet)
    std::fprintf(stderr, "%s: %.3f s, %.3g rays/s, %llu non-finite, wrote %s\n", est_name.c_str(), e.time_s,
                 e.time_s > 0 ? double(e.rays) / e.time_s : 0.0, (unsigned long long)e.nonfinite_total(),
                 o.common.out.c_str());
}

}  // namespace

void add_render_command(CLI::App& app) {
  static RenderOptions o;
  auto* cmd = app.add_subcommand(
      "render", "render the primal image and, with --param, one gradient image per parameter");
  add_common_options(*cmd, o.common, "results/render");
  cmd->add_option("--estimator", o.estimator,
                  "gradient estimator (see 'visgrad estimators'; default naive with --param, else none)");
  cmd->add_option("--param", o.param,
                  "parameters to differentiate, comma-separated, each a name or a shell-style glob such as "
                  "'*.translate.*' (see 'visgrad params SCENE')");
  cmd->callback([] { run_render(o); });
}

}  // namespace vg::cli
