#pragma once
// Gradient error metrics (ALGORITHMS.md §5). Every channel value of every pixel is one sample.
#include <vector>

#include "core/image.h"

namespace vg {

/// MAE_rel, the paper's Fig. 3 metric: mean |g − g_ref| over the values where |g_ref| > 1% of max |g_ref|,
/// divided by max |g_ref|. Throws std::invalid_argument if sizes differ or the reference is all zero.
double mae_rel(const Image& g, const Image& ref);
/// Root mean squared error over all values (not normalised).
double rmse(const Image& g, const Image& ref);
/// The worst value: max |g − g_ref| over every value, divided by max |g_ref| (a single pixel 14× off the
/// reference's scale reads 14, however few there are).
double max_rel(const Image& g, const Image& ref);
/// How much of the reference g points along: ⟨g, g_ref⟩ / ⟨g_ref, g_ref⟩ over every value (1 for the
/// reference itself, 0 for an estimate that misses it, negative for the wrong sign; noise averages out).
double projection(const Image& g, const Image& ref);

/// Mean |g − g_ref| over every value (not normalised, no mask): what pools over several parameters' gradients
/// (Σ mae / Σ ref_peak) where one of them may be zero everywhere.
double mean_abs_error(const Image& g, const Image& ref);

struct RunStatistics {
  int runs = 0;
  double mae = 0;       ///< mean over runs of mean_abs_error
  double ref_peak = 0;  ///< max |g_ref|
  double mae_rel = 0;   ///< mean over runs of MAE_rel
  double rmse = 0;      ///< mean over runs
  double bias_rel = 0;  ///< MAE_rel of the mean image of the runs (noise averages out, bias stays)
  double std_rel = -1;  ///< mean over the masked values of the std across runs, / max |g_ref|; −1 if runs < 2
  double max_rel = 0;     ///< the largest max_rel of any run
  double projection = 0;  ///< mean over runs
};
/// With a reference that is zero everywhere (a parameter that moves nothing in view) the relative metrics
/// are NaN and mae, rmse and ref_peak are still measured.
RunStatistics run_statistics(const std::vector<Image>& runs, const Image& ref);

}  // namespace vg
