#pragma once
// An experiment spec (experiments/NAME.json): a sweep of scenes × parameters × estimators × sample counts,
// with the settings of its fd references, expanded into independent cells. A cell is one `visgrad compare`
// process (all estimators that share command-line options share it, and so share one reference and one
// gradient-image row), so cells run in parallel with GNU parallel, or on other machines.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vg {

struct EstimatorVariant {
  std::string label;                 ///< name in the tables, e.g. "reparam-no-cv"
  std::string estimator;             ///< registry name, e.g. "reparam"
  std::vector<std::string> options;  ///< extra compare options, e.g. {"--no-cv"}
};

struct SceneEntry {
  std::string path;                 ///< resolved against the spec's folder
  std::string name;                 ///< file stem, for the tables
  std::vector<std::string> params;  ///< the spec's params unless the entry gives its own; names or globs
  std::string note;                 ///< one sentence on what the case probes, for the tables
  /// The entry's parameters are one cell (one compare call renders them all at once) instead of one each.
  bool together = false;
};

struct ExperimentSpec {
  std::string name, description, file;
  std::vector<SceneEntry> scenes;
  std::vector<EstimatorVariant> estimators;
  std::vector<int> spp;
  int runs = 1, width = 32, height = 32, reference_spp = 4096;
  double fd_eps = 0.03;
  uint64_t seed = 0;
  bool record_refusals = false;  ///< an estimator refusing a scene is an outcome (stability), not a failure
  bool reference_richardson = false;  ///< references are (4·g(h/2) − g(h))/3 (compare --reference-richardson)
  nlohmann::json settings;            ///< the effective spec (after --quick), for meta.json
};

/// Reads and checks a spec; with variant "quick" or "paper", that object of the spec overrides size, spp,
/// runs, reference_spp, reference_richardson, fd_eps, scenes, params and estimators. Throws
/// std::runtime_error naming the file and key at fault.
ExperimentSpec load_experiment_spec(const std::string& path, const std::string& variant = "");
/// Replaces each entry's globs (`*`, `?`, `[…]`) by the parameter names they match in its scene, which it
/// loads (only entries with globs); throws naming the file, scene and item that matches nothing.
void expand_param_globs(ExperimentSpec& spec);

struct Cell {
  std::string id;  ///< folder name under cells/
  const SceneEntry* scene = nullptr;
  std::vector<std::string> params;  ///< one parameter, or an entry's parameters `together`
  int spp = 0;
  std::vector<const EstimatorVariant*> variants;  ///< same options, one compare call
};

std::vector<Cell> expand_cells(const ExperimentSpec& spec);

/// The shell command line that runs one cell with `visgrad_exe`, writing into out_dir/cells/ID.
std::string cell_command(const ExperimentSpec& spec, const Cell& cell, const std::string& visgrad_exe,
                         const std::string& out_dir, const std::string& cache_dir, int threads);

/// Quotes a word for POSIX sh when it needs it.
std::string shell_quote(const std::string& word);
/// A cell's parameters as compare's --param list.
std::string join_params(const std::vector<std::string>& params);

}  // namespace vg
