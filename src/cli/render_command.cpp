// visgrad render SCENE [--estimator NAME] [--param P,...] ...: primal image and a gradient image per
// parameter; with --adjoint A.exr or --target T.exr, the gradient of one loss for every parameter
// (gradient.csv) from one adjoint pass.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "cli/cli_common.h"
#include "core/atomic_file.h"
#include "core/image.h"
#include "scene/parameters.h"

namespace vg::cli {

namespace {

struct RenderOptions {
  CommonOptions common;
  std::string estimator;
  std::string param;
  std::string adjoint, target;  ///< the adjoint request: ∂L/∂I, or the target of the L2 loss
};

// An image given on the command line, with the option's name in any error.
Image read_input_image(const std::string& option, const std::string& path) {
  try {
    return read_exr(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(option + ": " + e.what());
  }
}

// gradient.csv: param,value in `visgrad params` order.
void write_gradient_csv(const Scene& scene, const std::vector<Parameter>& params,
                        const std::vector<double>& g, const std::string& path) {
  std::map<std::string, size_t> order;
  for (const Parameter& p : list_parameters(scene)) order.emplace(p.name, order.size());
  std::vector<size_t> rows(params.size());
  for (size_t k = 0; k < rows.size(); ++k) rows[k] = k;
  std::sort(rows.begin(), rows.end(),
            [&](size_t a, size_t b) { return order.at(params[a].name) < order.at(params[b].name); });
  std::string text = "param,value\n";
  char value[64];
  for (size_t k : rows) {
    std::snprintf(value, sizeof value, "%.17g", g[k]);
    text += params[k].name + "," + value + "\n";
  }
  write_text_file(path, text);
}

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
  EstimateRequest req;
  req.scene = &scene;
  req.params = params;
  req.spp = effective_spp(o.common, scene);
  req.seed = o.common.seed;
  req.tiles = tile_options(o.common);
  req.options = estimator_options(o.common);
  print_warnings(est, scene, req.options);
  const bool adjoint = !o.adjoint.empty() || !o.target.empty();
  if (adjoint && params.empty()) throw std::runtime_error("--adjoint and --target need --param");
  // The adjoint or target, read and checked here so that its errors name the option and the file.
  auto input_image = [&](const std::string& option, const std::string& path, const std::string& what) {
    Image image = read_input_image(option, path);
    try {
      check_scene_image(scene, image, what);
    } catch (const std::exception& e) {
      throw std::runtime_error(option + " " + path + ": " + e.what());
    }
    return image;
  };
  Image adjoint_image, target;
  if (!o.adjoint.empty()) {
    adjoint_image = input_image("--adjoint", o.adjoint, "the adjoint");
    req.adjoint = &adjoint_image;
  }
  std::optional<double> loss;
  double primal_time_s = 0;  // --target's primal render
  Estimate e;
  if (!o.target.empty()) {
    target = input_image("--target", o.target, "the target");
    LossGradient lg = run_loss_gradient(est, req, target);
    e = std::move(lg.estimate);
    loss = lg.loss;
    primal_time_s = lg.primal_time_s;
  } else {
    e = run_estimator(est, req);
  }

  make_output_dir(o.common.out);
  namespace fs = std::filesystem;
  const fs::path dir(o.common.out);
  // The other kind of request's gradients, from an earlier run into this folder, would read as this one's.
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const bool images = name.rfind("grad.", 0) == 0 || name.rfind("grad_", 0) == 0;
    if (adjoint ? images : name == "gradient.csv") fs::remove(entry.path());
  }
  write_exr(e.primal, (dir / "primal.exr").string());
  write_png_radiance(e.primal, (dir / "primal.png").string());
  // One parameter: grad.exr / grad.png; several: grad_<param>.exr / .png each; an adjoint request: no
  // images, gradient.csv.
  nlohmann::json names = nlohmann::json::array(), per_param = nlohmann::json::object();
  if (adjoint) {
    write_gradient_csv(scene, params, e.adjoint_gradient, (dir / "gradient.csv").string());
    for (size_t k = 0; k < params.size(); ++k) {
      names.push_back(params[k].name);
      per_param[params[k].name] = e.nonfinite[k];
    }
  }
  for (size_t k = 0; k < params.size() && !adjoint; ++k) {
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
      {"time_s", e.time_s + primal_time_s},
      {"rays", e.rays},
      {"rays_per_s", e.time_s > 0 ? double(e.rays) / e.time_s : 0.0},
      {"peak_rss_mb", peak_rss_mb()},
      {"nonfinite", e.nonfinite_total()},
      {"nonfinite_per_param", per_param}};
  if (adjoint) run["adjoint"] = o.adjoint.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.adjoint);
  if (adjoint) run["target"] = o.target.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.target);
  if (loss) run["loss"] = *loss;
  if (adjoint) run["adjoint_time_s"] = e.time_s;  // the adjoint pass alone (time_s adds --target's primal)
  write_text_file((dir / "run.json").string(), run.dump(2) + "\n");
  if (!o.common.quiet)
    std::fprintf(stderr, "%s: %.3f s, %.3g rays/s, %llu non-finite, wrote %s\n", est_name.c_str(),
                 e.time_s + primal_time_s, e.time_s > 0 ? double(e.rays) / e.time_s : 0.0,
                 (unsigned long long)e.nonfinite_total(), o.common.out.c_str());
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
  auto* adjoint =
      cmd->add_option("--adjoint", o.adjoint,
                      "EXR of dL/dI (the image's size, RGB): write gradient.csv, the gradient of L for "
                      "every --param, from one adjoint pass (fd: two renders per parameter), instead of "
                      "gradient images");
  cmd->add_option("--target", o.target,
                  "EXR target T: as --adjoint for the L2 loss |I - T|^2 / (W H 3) (run.json gives the loss)")
      ->excludes(adjoint);
  cmd->callback([] { run_render(o); });
}

}  // namespace vg::cli
