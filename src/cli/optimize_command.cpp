// visgrad optimize SPEC: fit pose parameters, or a heightfield coarse to fine, to a target image with each
// estimator's gradients (Ceres Levenberg–Marquardt, or Adam), writing loss and parameter-error curves,
// snapshots and a summary.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli/cli_common.h"
#include "core/atomic_file.h"
#include "core/image.h"
#include "core/number_text.h"
#include "optimize/fit.h"
#include "optimize/heightfield_stages.h"
#include "optimize/optimize_spec.h"
#include "optimize/scene_at.h"
#include "optimize/surface_stages.h"
#include "scene/camera_reader.h"
#include "scene/scene_loader.h"

namespace vg::cli {

namespace {

namespace fs = std::filesystem;

struct OptimizeOptions {
  std::string spec, out, fit;
  std::vector<std::string> estimators;
  bool quick = false, quiet = false;
  int threads = 0;
  std::map<std::string, std::string> numbers;  ///< estimator options (add_estimator_options)
  std::map<std::string, bool> flags;
};

struct Outcome {
  std::string estimator;
  FitResult fit;
  std::vector<int> controls;          ///< staged problems: each iteration's control grid size
  std::vector<int> texture;           ///< surface problems: each iteration's texture resolution
  std::vector<double> texture_error;  ///< surface problems: per iteration
  Image heights;                      ///< heightfield problems: the final surface's heights
  std::vector<double> grid;           ///< heightfield problems: the final control values, every node
};

std::string stage_list(const HeightfieldStages& hs) {
  std::string s;
  for (size_t k = 0; k < hs.controls.size(); ++k)
    s += (k ? ", " : "") + std::to_string(hs.controls[k]) + "×" + std::to_string(hs.controls[k]) +
         " controls (" + std::to_string(hs.iterations[k]) + " iterations)";
  return s;
}

// A surface problem's final grids (the last stage's fitted ones, `x` in parameter order: the map's nodes,
// then the texels, each row-major with j along v) as grey float EXR, one node or texel per pixel: a viewer
// opens them, and summary.json stays small (fig8_starfish's final grids are 20,480 values per estimator).
// Sizes (nodes or texels per side) of the final map and texture, 0 for a grid not fitted.
std::pair<int, int> fitted_grid_sizes(const SurfaceStages& st, const Outcome& oc) {
  return {st.fits_shape() ? oc.controls.back() : 0,
          st.textured() && st.fits_texture() ? oc.texture.back() : 0};
}

void write_surface_grids(const SurfaceStages& st, const Outcome& oc, const std::vector<double>& x,
                         const fs::path& dir) {
  size_t at = 0;
  auto grid = [&](int n, const char* file) {
    Image image(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i, ++at) image.set(i, j, {x.at(at), x.at(at), x.at(at)});
    write_exr(image, (dir / file).string());
  };
  const auto [controls, texture] = fitted_grid_sizes(st, oc);
  if (controls) grid(controls, "displacement_final.exr");
  if (texture) grid(texture, "texture_final.exr");
  if (at != x.size())
    throw std::logic_error("surface grids: " + std::to_string(at) + " of " + std::to_string(x.size()) +
                           " final values written");
}

// A camera of the spec ("views", "novel_view") in the scene's camera format, at the spec's size.
Camera view_camera(const OptimizeSpec& spec, const nlohmann::json& view, const std::string& where) {
  Camera camera = load_camera(view, spec.file, where);
  camera.width = spec.width, camera.height = spec.height;
  return camera;
}

std::string csv_of(const OptimizeSpec& spec, const Outcome& oc) {
  const bool surface = !spec.surface.object.empty();
  const bool textured = surface && spec.surface.textured();
  const bool staged = !spec.heightfield.object.empty() || surface;
  std::ostringstream csv;
  csv << "iteration," << (staged ? "controls," : "") << (textured ? "texture," : "")
      << "time_s,loss,param_error" << (textured ? ",texture_error" : "");
  if (!staged)
    for (const auto& p : spec.params) csv << ',' << p;
  csv << "\n";
  for (size_t r = 0; r < oc.fit.iterations.size(); ++r) {
    const FitIteration& it = oc.fit.iterations[r];
    csv << it.iteration << ',';
    if (staged) csv << oc.controls[r] << ',';
    if (textured) csv << oc.texture[r] << ',';
    csv << it.time_s << ',' << it.loss << ',' << it.param_error;
    if (textured) csv << ',' << oc.texture_error[r];
    if (!staged)
      for (double v : it.x) csv << ',' << v;
    csv << "\n";
  }
  return csv.str();
}

void run_optimize(const OptimizeOptions& o) {
  OptimizeSpec spec = load_optimize_spec(o.spec, o.quick);
  const bool surface = !spec.surface.object.empty();
  const bool textured = surface && spec.surface.textured();
  if (!o.fit.empty()) {
    if (!surface) throw std::runtime_error("--fit: " + o.spec + " is not a surface problem");
    if (!textured && o.fit != "shape")
      throw std::runtime_error("--fit: " + o.spec + " has no textured material; only the shape is fitted");
    spec.surface.fitted = o.fit == "shape"     ? SurfaceStages::Fitted::kShape
                          : o.fit == "texture" ? SurfaceStages::Fitted::kTexture
                                               : SurfaceStages::Fitted::kBoth;
    spec.settings["surface"]["fit"] = o.fit;
  }
  const bool staged = !spec.heightfield.object.empty();
  // The truth: the scene as written, or for a surface problem the spec's truth grids on it.
  Scene truth = surface ? surface_truth_scene(spec.scene, spec.surface) : load_scene(spec.scene);
  truth.camera.width = spec.width, truth.camera.height = spec.height;
  FitProblem problem;
  problem.base = &truth;
  for (size_t k = 0; k < spec.views.size(); ++k)
    problem.views.push_back(view_camera(spec, spec.views[k], "views[" + std::to_string(k) + "]"));
  const std::optional<Camera> novel =
      spec.novel_view.is_null() ? std::nullopt
                                : std::optional<Camera>(view_camera(spec, spec.novel_view, "novel_view"));
  for (const auto& name : spec.params) {
    problem.params.push_back(find_parameter(truth, name));
    check_fit_parameter(problem.params.back());
  }
  problem.start = spec.start;
  // A heightfield problem's parameters exist on its flat stage scenes; the first stage's stand for them in
  // the checks below (and show a wrong object or shape before anything renders).
  const Scene first_stage =
      staged ? flat_heightfield_scene(spec.scene, spec.heightfield.object, spec.heightfield.controls.front())
      : surface ? surface_stage_scene(spec.scene, spec.surface, spec.surface.controls.front(),
                                      spec.surface.texture.front())
                : Scene();
  const Parameter checked = staged    ? height_parameters(first_stage, spec.heightfield.object).front()
                            : surface ? surface_parameters(first_stage, spec.surface).front()
                                      : problem.params.front();
  problem.spp = spec.spp;
  problem.seed = spec.seed;
  problem.fresh_seeds = spec.fresh_seeds;
  problem.rate_decay = spec.rate_decay;
  problem.rate_warmup = spec.rate_warmup;
  problem.rate_warmup_texels_only = spec.rate_warmup_texels_only;
  problem.time_budget_s = spec.time_budget;
  problem.equal_travel = spec.equal_travel;
  problem.match_mean_luminance = spec.match_mean_luminance;
  problem.tiles.threads = o.threads;
  // The spec's estimator options, the command line's added (a number given in both: the command line's).
  std::map<std::string, std::string> numbers = o.numbers;
  std::map<std::string, bool> flags = o.flags;
  for (const auto& [name, value] : spec.option_numbers)
    if (numbers[name].empty()) numbers[name] = nlohmann::json(value).dump();  // round-trips the double
  for (const std::string& name : spec.option_flags) flags[name] = true;
  problem.options = estimator_options(numbers, flags);
  // What the fits took goes into summary.json with the spec's settings, under the spec's key.
  spec.settings.erase("estimator_options");
  for (const auto& [name, text] : numbers) {
    double value;
    if (!text.empty() && parse_number(text, value)) spec.settings["estimator_options"][name] = value;
  }
  for (const auto& [name, on] : flags)
    if (on) spec.settings["estimator_options"][name] = true;
  const std::vector<std::string> estimators = o.estimators.empty() ? spec.estimators : o.estimators;
  for (const auto& name : estimators) {
    const Estimator& e = find_estimator(name);
    if (!e.differentiates()) throw std::runtime_error("estimator '" + name + "' produces no gradient");
    e.check_supported(staged || surface ? first_stage : truth, std::span<const Parameter>(&checked, 1));
    print_warnings(e, staged || surface ? first_stage : truth, problem.options);
  }
  const std::string out = o.out.empty() ? "results/optimize/" + spec.name + (o.quick ? "-quick" : "") : o.out;

  // The target: an image file, or the truth rendered with more samples and another seed than the fit's own
  // renders.
  if (!spec.target.empty()) {
    problem.target = read_exr(spec.target);
    if (problem.target.width() != spec.width || problem.target.height() != spec.height)
      throw std::runtime_error(spec.file + ": target " + spec.target + " is " +
                               std::to_string(problem.target.width()) + "×" +
                               std::to_string(problem.target.height()) + ", the spec's size is " +
                               std::to_string(spec.width) + "×" + std::to_string(spec.height));
    for (double v : problem.target.values())
      if (!std::isfinite(v))
        throw std::runtime_error(spec.file + ": target " + spec.target + " has non-finite pixels");
  } else {
    FitProblem target_render = problem;
    target_render.spp = spec.target_spp;
    target_render.seed = spec.seed + 7919;
    problem.target = render_for_fit(target_render, truth);
  }
  for (double& v : problem.target.values()) v *= spec.target_scale;

  // The final shape seen from a camera no residual was taken in, at the target's spp.
  auto render_novel = [&](const Scene& at) {
    FitProblem single = problem;
    single.views.clear();
    single.spp = spec.target_spp;
    Scene seen = at;
    seen.camera = *novel;
    return render_for_fit(single, seen);
  };
  std::vector<Outcome> outcomes;
  std::vector<std::pair<std::string, Image>> snapshots;  // written once every fit succeeded
  if (novel) snapshots.emplace_back("truth_novel_view.png", render_novel(truth));
  for (const auto& name : estimators) {
    problem.estimator = name;
    auto observe = [&](const FitIteration& it, const Scene& at_x) {
      if (!o.quiet) {
        std::fprintf(stderr, "%s %s: iteration %d, loss %.4g, parameter error %.4f\n", spec.name.c_str(),
                     name.c_str(), it.iteration, it.loss, it.param_error);
      }
      for (int k : spec.snapshots)
        if (k == it.iteration)
          snapshots.emplace_back(name + "/iteration_" + std::to_string(k) + ".png",
                                 render_for_fit(problem, at_x));
    };
    const Solver solve = [&](const FitProblem& p, int iterations, const FitObserver& obs) {
      if (spec.solver == "adam") return fit_adam(p, iterations, spec.learning_rate, obs);
      if (spec.solver == "lbfgs") return fit_lbfgs(p, iterations, obs);
      return fit_levenberg_marquardt(p, iterations, obs);
    };
    Outcome oc{name, {}, {}, {}, {}, {}, {}};
    if (surface) {
      SurfaceFit fit = fit_surface_stages(problem, truth, spec.scene, spec.surface, solve, observe);
      if (novel && outcomes.empty()) snapshots.emplace_back("start_novel_view.png", render_novel(fit.start));
      snapshots.emplace_back(name + "/final.png", render_for_fit(problem, fit.final));
      if (novel) snapshots.emplace_back(name + "/final_novel_view.png", render_novel(fit.final));
      oc.fit = std::move(fit.fit);
      oc.controls = std::move(fit.controls);
      oc.texture = std::move(fit.texture);
      oc.texture_error = std::move(fit.texture_error);
    } else if (staged) {
      StagedFit staged_fit =
          fit_heightfield_stages(problem, truth, spec.scene, spec.heightfield, solve, observe);
      if (novel && outcomes.empty())
        snapshots.emplace_back("start_novel_view.png", render_novel(staged_fit.flat));
      snapshots.emplace_back(name + "/final.png", render_for_fit(problem, staged_fit.final));
      if (novel) snapshots.emplace_back(name + "/final_novel_view.png", render_novel(staged_fit.final));
      oc.fit = std::move(staged_fit.fit);
      oc.controls = std::move(staged_fit.controls);
      oc.heights = height_image(staged_fit.flat, staged_fit.final, spec.heightfield.object);
      oc.grid = std::move(staged_fit.grid);
    } else {
      oc.fit = solve(problem, spec.iterations, observe);
      const Scene final_scene = scene_at(truth, problem.params, oc.fit.iterations.back().x);
      snapshots.emplace_back(name + "/final.png", render_for_fit(problem, final_scene));
      if (novel) snapshots.emplace_back(name + "/final_novel_view.png", render_novel(final_scene));
    }
    outcomes.push_back(std::move(oc));
  }

  // Everything goes into a fresh folder beside `out`, which then replaces it whole: no file of an earlier
  // run (another estimator's folder, a snapshot) survives next to this run's summary.
  const std::string staging = out + ".tmp-" + std::to_string(::getpid());
  fs::remove_all(staging);
  make_output_dir(staging);
  write_png_radiance(problem.target, (fs::path(staging) / "target.png").string());
  for (const auto& oc : outcomes) {
    fs::create_directories(fs::path(staging) / oc.estimator);
    write_text_file((fs::path(staging) / oc.estimator / "iterations.csv").string(), csv_of(spec, oc));
    if (surface)
      write_surface_grids(spec.surface, oc, oc.fit.iterations.back().x, fs::path(staging) / oc.estimator);
  }
  if (staged) {  // heights on one diverging scale, the truth's: blue below the flat start, red above
    const Image truth_heights = height_image(first_stage, truth, spec.heightfield.object);
    const double scale =
        write_png_gradient(truth_heights, (fs::path(staging) / "truth_heights.png").string());
    for (const auto& oc : outcomes)
      write_png_gradient(oc.heights, (fs::path(staging) / oc.estimator / "heights_final.png").string(),
                         scale);
  }
  for (const auto& [file, image] : snapshots) write_png_radiance(image, (fs::path(staging) / file).string());
  std::ostringstream csv, md;
  nlohmann::json summary = {
      {"spec", spec.file}, {"settings", spec.settings}, {"results", nlohmann::json::array()}};
  csv << "estimator,iterations,time_s,loss_start,loss_final,param_error_final"
      << (textured ? ",texture_error_final" : "");
  for (const auto& p : spec.params) csv << ',' << p;  // a heightfield's final controls are in summary.json
  csv << "\n";
  const std::string error_definition =
      surface
          ? "Parameter error: the RMS distance of the vertices of " + spec.surface.object +
                " that a view sees from the truth's, over the start's (1 at the start, 0 at the truth)" +
                (textured ? "; texture error likewise for the albedo at the uvs of those vertices that the "
                            "light reaches. "
                          : "; no texture is fitted. ") +
                std::to_string(std::max<size_t>(1, spec.views.size())) +
                " views, stacked top to bottom in every image." +
                (spec.surface.fitted == SurfaceStages::Fitted::kShape
                     ? " Only the shape is fitted: the texture is held at the truth."
                 : spec.surface.fitted == SurfaceStages::Fitted::kTexture
                     ? " Only the texture is fitted: the shape is held at the truth."
                     : "")
      : staged
          ? "Parameter error: the RMS distance of the heightfield's vertices from the truth's, over the flat "
            "start's (1 at the start, 0 at the truth); stages of " +
                stage_list(spec.heightfield) + "."
          : "Parameter error sqrt(mean (x_i / start_i)²): 1 at the start, 0 at the truth.";
  md << "# optimize: " << spec.name << "\n\n"
     << spec.description << "\n\n"
     << spec.width << "×" << spec.height << ", " << spec.spp << " spp per render, target "
     << (spec.target.empty() ? std::to_string(spec.target_spp) + " spp" : spec.target) << ", " << spec.solver
     << ", "
     << (spec.time_budget > 0 ? std::to_string(int(std::lround(spec.time_budget))) +
                                    " s of stepping per estimator (stages share it as their iterations do)"
                              : std::to_string(spec.iterations) + " iterations at most")
     << (spec.equal_travel ? ", each step's rate scaled by its cost over the plan's (equal travel)" : "")
     << (spec.rate_warmup > 0 ? ", the rate rising over the first " + std::to_string(spec.rate_warmup) +
                                    " steps of each stage after the first" +
                                    (spec.rate_warmup_texels_only ? " for the texels" : "")
                              : "")
     << (spec.match_mean_luminance ? ", each render scaled to the target's mean luminance" : "") << ". "
     << error_definition << " Snapshots are written for the "
     << "iterations a fit reached (Levenberg–Marquardt stops early when it cannot decrease the loss).\n\n"
     << "| estimator | iterations | time (s) | loss start | loss final | parameter error |"
     << (textured ? " texture error |\n|---|---|---|---|---|---|---|\n" : "\n|---|---|---|---|---|---|\n");
  for (const auto& oc : outcomes) {
    const FitIteration &first = oc.fit.iterations.front(), &last = oc.fit.iterations.back();
    csv << oc.estimator << ',' << last.iteration << ',' << last.time_s << ',' << first.loss << ','
        << last.loss << ',' << last.param_error;
    if (textured) csv << ',' << oc.texture_error.back();
    if (!staged && !surface)  // a staged problem's final values are in summary.json
      for (double v : last.x) csv << ',' << v;
    csv << "\n";
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %d | %.1f | %.4g | %.4g | %.4f |", oc.estimator.c_str(),
                  last.iteration, last.time_s, first.loss, last.loss, last.param_error);
    md << line;
    if (textured) {
      std::snprintf(line, sizeof line, " %.4f |", oc.texture_error.back());
      md << line;
    }
    md << "\n";
    nlohmann::json row = {
        {"estimator", oc.estimator},
        {"iterations", last.iteration},
        {"time_s", last.time_s},
        {"loss_start", first.loss},
        {"loss_final", last.loss},
        {"param_error_final", last.param_error},
        {"texture_error_final", textured ? nlohmann::json(oc.texture_error.back()) : nlohmann::json(nullptr)},
        {"solver", oc.fit.report}};
    if (surface) {  // the values are in the EXR grids (write_surface_grids); 0: that grid was not fitted
      const auto [controls, texture] = fitted_grid_sizes(spec.surface, oc);
      row["grids_final"] = {{"controls", controls}, {"texture", texture}};
    } else {
      row["x_final"] = staged ? oc.grid : last.x;
    }
    summary["results"].push_back(std::move(row));
  }
  write_text_file((fs::path(staging) / "summary.csv").string(), csv.str());
  write_text_file((fs::path(staging) / "summary.md").string(), md.str());
  write_text_file((fs::path(staging) / "summary.json").string(), summary.dump(2) + "\n");
  fs::remove_all(out);
  fs::rename(staging, out);
  if (!o.quiet) std::fprintf(stderr, "%s: %s/summary.md\n", spec.name.c_str(), out.c_str());
  std::printf("%s", md.str().c_str());
}

}  // namespace

void add_optimize_command(CLI::App& app) {
  static OptimizeOptions o;
  auto* cmd = app.add_subcommand(
      "optimize",
      "fit pose parameters or a heightfield to a target image with each estimator's gradients (Ceres or "
      "Adam)");
  cmd->add_option("spec", o.spec, "problem spec (experiments/optimize/NAME.json)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--estimators", o.estimators, "comma-separated estimators (default: the spec's)")
      ->delimiter(',');
  cmd->add_flag("--quick", o.quick, "the spec's reduced version (its \"quick\" settings)");
  cmd->add_option("--out", o.out, "output folder (default results/optimize/NAME)");
  cmd->add_option("--threads", o.threads, "threads for each render, BVH build included (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option(
         "--fit", o.fit,
         "surface problems: fit both grids, or the shape or the texture alone with the other held at "
         "the truth (default: the spec's \"fit\")")
      ->check(CLI::IsMember({"both", "shape", "texture"}));
  add_estimator_options(*cmd, o.numbers, o.flags);
  cmd->add_flag("--quiet", o.quiet, "no progress on stderr");
  cmd->callback([] { run_optimize(o); });
}

}  // namespace vg::cli
