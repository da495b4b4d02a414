#pragma once
// What the subcommands share: the options every render takes, and how a scene is prepared from them.
#include <CLI/CLI.hpp>
#include <map>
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
  /// The estimator options given (option_table.h), by name: numbers as given ("": not given), and flags.
  std::map<std::string, std::string> numbers;
  std::map<std::string, bool> flags;
  bool quiet = false;
  std::string out;
};

/// Adds SCENE, --spp, --seed, --size, --threads, --fd-eps, --quiet, --out.
void add_common_options(CLI::App& cmd, CommonOptions& o, const std::string& default_out);

/// Adds one option per estimator option of option_table.h (--aux-rays, --emitter-convolution, ...), into
/// `numbers` (as given, "" if not) and `flags`.
void add_estimator_options(CLI::App& cmd, std::map<std::string, std::string>& numbers,
                           std::map<std::string, bool>& flags);

/// Loads the scene and applies --size; throws with a one-line message on any problem.
Scene prepare_scene(const CommonOptions& o);
int effective_spp(const CommonOptions& o, const Scene& scene);
/// The estimator options the command line set; throws std::invalid_argument ("--aux-rays: 9 is not in
/// [1, 8]") for a value out of its option's range.
EstimatorOptions estimator_options(const CommonOptions& o);
/// The same from the options add_estimator_options filled.
EstimatorOptions estimator_options(const std::map<std::string, std::string>& numbers,
                                   const std::map<std::string, bool>& flags);
TileOptions tile_options(const CommonOptions& o);

/// Creates the output folder (after every input was checked, so failures leave nothing behind).
void make_output_dir(const std::string& dir);

void add_render_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_experiment_command(CLI::App& app);
void add_optimize_command(CLI::App& app);
void add_info_commands(CLI::App& app);

}  // namespace vg::cli
