#pragma once
// What the subcommands share: the options every render takes, and how a scene is prepared from them.
#include <CLI/CLI.hpp>
#include <string>

#include "estimators/estimator.h"

namespace vg::cli {

struct CommonOptions {
  std::string scene_path;
  std::string size;  ///< "WxH", empty: the scene's
  int spp = 0;       ///< 0: the scene's
  uint64_t seed = 0;
  int threads = 0;
  double fd_eps = 1e-3;
  ReparamOptions reparam;
  bool no_cv = false, no_light_border = false, no_convolution = false;
  EdgeOptions edge;
  bool no_primary_edges = false, no_secondary_edges = false, edge_linear_scan = false;
  bool quiet = false;
  std::string out;
};

/// Adds SCENE, --spp, --seed, --size, --threads, --fd-eps, --quiet, --out.
void add_common_options(CLI::App& cmd, CommonOptions& o, const std::string& default_out);

/// Loads the scene and applies --size; throws with a one-line message on any problem.
Scene prepare_scene(const CommonOptions& o);
/// Sets the camera's size from "WxH" (empty: unchanged); throws "--size: …" on anything else.
void apply_size(Scene& scene, const std::string& size);
int effective_spp(const CommonOptions& o, const Scene& scene);
/// The estimator options the command line set.
EstimatorOptions estimator_options(const CommonOptions& o);
TileOptions tile_options(const CommonOptions& o);

/// The estimator a render uses: `name`, or (empty) naive with parameters and none without. Throws when a
/// gradient estimator gets no parameters or `none` gets some, naming the option (`param_word`) and where to
/// list them (`list_hint`).
const Estimator& render_estimator(const std::string& name, bool has_params, const std::string& param_word,
                                  const std::string& list_hint);

/// Creates the output folder (after every input was checked, so failures leave nothing behind).
void make_output_dir(const std::string& dir);

void add_render_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_experiment_command(CLI::App& app);
void add_optimize_command(CLI::App& app);
void add_info_commands(CLI::App& app);

}  // namespace vg::cli
