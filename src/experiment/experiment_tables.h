#pragma once
// Merging the cells of an experiment into what a paper table shows: results/NAME/table.csv and table.md (one
// row per scene × parameter × spp × estimator, with the cell's gradient images) and meta.json (commit,
// machine, settings, wall time).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiment/experiment_spec.h"

namespace vg {

/// Reads out_dir/cells/ID/compare.json of every cell and writes the tables and meta.json atomically.
/// `run` (commit, machine, wall_time_s, …) goes into meta.json. Throws, writing nothing, when any cell
/// has no result (naming how many and the first).
void collect_experiment(const ExperimentSpec& spec, const std::vector<Cell>& cells,
                        const std::string& out_dir, const nlohmann::json& run);

}  // namespace vg
