#pragma once
// One comparison of gradient estimators against a reference (ALGORITHMS.md §5), what `visgrad compare` and
// the Python module's compare() share: the references (a file, fd, or Richardson-extrapolated fd), the
// reference's own noise floor (an independent reference of the same settings), the runs of each estimator
// and their error statistics, and the JSON the command prints with --json.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimators/reference_cache.h"
#include "metrics/error_metrics.h"

namespace vg {

struct CompareSettings {
  std::vector<Parameter> params;
  std::vector<std::string> estimators;
  int spp = 16;
  uint64_t seed = 0;
  int runs = 1;
  EstimatorOptions options;  ///< options.fd_eps is also the fd reference's step h
  TileOptions tiles;
  std::string reference_file;  ///< a reference EXR (one parameter) instead of fd
  int reference_spp = 1024;
  std::string cache_dir = "results/cache";
  /// The reference is (4·g(h/2) − g(h))/3, both fd at reference_spp and the same seed: the O(h²) term of
  /// central differences cancels (Richardson extrapolation), the noise grows (about 4/3 of g(h/2)'s).
  bool richardson = false;
  /// Also renders an independent reference (same settings, another seed) and reports the MAE_rel between
  /// the two: the noise floor below which no estimator's error means anything.
  bool reference_error = true;
  bool record_refusals = false;  ///< an estimator that refuses the scene is a row, not an error
  bool quiet = false;  ///< no progress lines (an estimator's warnings still print)
};

struct CompareReference {
  Image gradient;
  double time_s = 0;
  std::string path;             ///< the file, or the cached EXR (of g(h/2) when Richardson)
  /// MAE_rel against the independent reference; −1 when not measured. It holds both references' noise (about
  /// √2 times one reference's own error, when the noise dominates).
  double reference_error = -1;
};

struct CompareRow {
  std::string estimator, param;
  int spp = 0;
  double time_s = 0;  ///< mean per run, for all the parameters of the run
  uint64_t nonfinite = 0;
  std::string refused;  ///< the estimator's Unsupported message, if it refused the scene
  RunStatistics stats;
  Image first_gradient;
};

struct CompareResult {
  std::vector<CompareReference> references;  ///< one per parameter
  std::vector<CompareRow> rows;              ///< one per (estimator, parameter), estimators outer
  Image first_primal;                        ///< the first estimator's first run (empty if all refused)
  nlohmann::json json;                       ///< what `compare --json` prints
};

/// Seed offsets of the reference and of its independent twin, so that neither shares noise with the runs.
constexpr uint64_t kReferenceSeedOffset = 1000003;
constexpr uint64_t kIndependentReferenceSeedOffset = 2000003;

/// Checks every estimator (refusals recorded or thrown), renders or reads the references, runs the
/// estimators; throws std::runtime_error with a one-line message on bad input. scene_label names the scene
/// in the JSON.
CompareResult compare_estimators(const Scene& scene, const CompareSettings& settings,
                                 const std::string& scene_label);

}  // namespace vg
