#include "cli/cli_common.h"

#include <filesystem>
#include <stdexcept>

#include "core/number_text.h"
#include "estimators/option_table.h"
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
  add_estimator_options(cmd, o.numbers, o.flags);
  cmd.add_flag("--quiet", o.quiet, "no progress on stderr");
  o.out = default_out;
  cmd.add_option("--out", o.out, "output folder")->capture_default_str();
}

void add_estimator_options(CLI::App& cmd, std::map<std::string, std::string>& numbers,
                           std::map<std::string, bool>& flags) {
  // From their table (estimators/option_table.h): checked when the request is made.
  for (const OptionSpec& spec : estimator_options_table()) {
    const std::string help =
        spec.estimators + ": " + spec.help +
        (spec.kind == OptionSpec::Kind::kFlag ? "" : " (default " + spec.default_text + ")");
    if (spec.kind == OptionSpec::Kind::kFlag)
      cmd.add_flag("--" + spec.name, flags[spec.name], help);
    else
      cmd.add_option("--" + spec.name, numbers[spec.name], help);
  }
}

Scene prepare_scene(const CommonOptions& o) {
  Scene scene = load_scene(o.scene_path);
  apply_size(scene, o.size);
  return scene;
}

int effective_spp(const CommonOptions& o, const Scene& scene) { return o.spp > 0 ? o.spp : scene.render.spp; }

EstimatorOptions estimator_options(const CommonOptions& o) {
  EstimatorOptions e = estimator_options(o.numbers, o.flags);
  e.fd_eps = o.fd_eps;
  return e;
}

EstimatorOptions estimator_options(const std::map<std::string, std::string>& numbers,
                                   const std::map<std::string, bool>& flags) {
  EstimatorOptions e;
  for (const auto& [name, text] : numbers) {
    if (text.empty()) continue;  // not given
    double value;
    if (!parse_number(text, value))
      throw std::invalid_argument("--" + name + ": '" + text + "' is not a number");
    set_estimator_option(e, *find_estimator_option(name), value);
  }
  for (const auto& [name, on] : flags)
    if (on) set_estimator_option(e, *find_estimator_option(name), 1);
  return e;
}

TileOptions tile_options(const CommonOptions& o) {
  TileOptions t;
  t.threads = o.threads;
  t.progress = !o.quiet;
  return t;
}

void make_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create output folder (" + ec.message() + ")");
}

}  // namespace vg::cli
