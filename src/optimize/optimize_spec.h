#pragma once
// An inverse-rendering problem (experiments/optimize/NAME.json): a ground-truth scene, the pose parameters to
// recover and where they start, how the target is rendered, the solver, and the estimators to compare.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vg {

struct OptimizeSpec {
  std::string name, description, file, scene;  ///< scene resolved against the spec's folder
  std::vector<std::string> params;
  std::vector<double> start;  ///< offsets from the truth (the scene as written), each non-zero
  int width = 32, height = 32, spp = 16, target_spp = 256, iterations = 15;
  uint64_t seed = 0;
  std::string solver = "levenberg_marquardt";  ///< or "adam"
  double learning_rate = 0.05;                 ///< adam: step as a fraction of |start_i|
  std::vector<std::string> estimators;
  std::vector<int> snapshots;  ///< iterations whose image is written
  nlohmann::json settings;     ///< the effective spec, for summary.json
};

/// Reads and checks a spec; with quick, its "quick" object's keys replace the top-level ones. Throws
/// std::runtime_error naming the file and key at fault.
OptimizeSpec load_optimize_spec(const std::string& path, bool quick);

}  // namespace vg
