#include "metrics/error_metrics.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace vg {

namespace {

void check_sizes(const Image& g, const Image& ref) {
  if (g.width() != ref.width() || g.height() != ref.height())
    throw std::invalid_argument("image sizes differ: " + std::to_string(g.width()) + "x" +
                                std::to_string(g.height()) + " vs reference " + std::to_string(ref.width()) +
                                "x" + std::to_string(ref.height()));
}

// max |ref| and the mask of values that count (|ref| > 1% of the max).
double reference_max(const Image& ref) {
  double m = 0;
  for (double v : ref.values()) m = std::max(m, std::abs(v));
  if (!(m > 0)) throw std::invalid_argument("the reference gradient is zero everywhere");
  return m;
}

}  // namespace

double mae_rel(const Image& g, const Image& ref) {
  check_sizes(g, ref);
  const double m = reference_max(ref), threshold = 0.01 * m;
  double sum = 0;
  size_t count = 0;
  for (size_t i = 0; i < ref.values().size(); ++i) {
    if (std::abs(ref.values()[i]) <= threshold) continue;
    sum += std::abs(g.values()[i] - ref.values()[i]);
    ++count;
  }
  return sum / double(count) / m;
}

double rmse(const Image& g, const Image& ref) {
  check_sizes(g, ref);
  double sum = 0;
  for (size_t i = 0; i < ref.values().size(); ++i) sum += std::pow(g.values()[i] - ref.values()[i], 2);
  return std::sqrt(sum / double(ref.values().size()));
}

double max_rel(const Image& g, const Image& ref) {
  check_sizes(g, ref);
  const double m = reference_max(ref);
  double worst = 0;
  for (size_t i = 0; i < ref.values().size(); ++i)
    worst = std::max(worst, std::abs(g.values()[i] - ref.values()[i]));
  return worst / m;
}

double projection(const Image& g, const Image& ref) {
  check_sizes(g, ref);
  reference_max(ref);  // refuses an all-zero reference
  double along = 0, norm = 0;
  for (size_t i = 0; i < ref.values().size(); ++i)
    along += g.values()[i] * ref.values()[i], norm += ref.values()[i] * ref.values()[i];
  return along / norm;
}

double mean_abs_error(const Image& g, const Image& ref) {
  check_sizes(g, ref);
  double sum = 0;
  for (size_t i = 0; i < ref.values().size(); ++i) sum += std::abs(g.values()[i] - ref.values()[i]);
  return sum / double(ref.values().size());
}

RunStatistics run_statistics(const std::vector<Image>& runs, const Image& ref) {
  if (runs.empty()) throw std::invalid_argument("no runs");
  RunStatistics s;
  s.runs = int(runs.size());
  for (double v : ref.values()) s.ref_peak = std::max(s.ref_peak, std::abs(v));
  if (!(s.ref_peak > 0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.mae_rel = s.bias_rel = s.std_rel = s.max_rel = s.projection = nan;
    for (const Image& r : runs) {
      s.mae += mean_abs_error(r, ref) / runs.size();
      s.rmse += rmse(r, ref) / runs.size();
    }
    return s;
  }
  Image mean(ref.width(), ref.height());
  for (const Image& r : runs) {
    s.mae_rel += mae_rel(r, ref) / runs.size();
    s.mae += mean_abs_error(r, ref) / runs.size();
    s.rmse += rmse(r, ref) / runs.size();
    s.max_rel = std::max(s.max_rel, max_rel(r, ref));
    s.projection += projection(r, ref) / runs.size();
    for (size_t i = 0; i < r.values().size(); ++i) mean.values()[i] += r.values()[i] / runs.size();
  }
  s.bias_rel = mae_rel(mean, ref);
  if (runs.size() >= 2) {
    const double m = reference_max(ref), threshold = 0.01 * m;
    double sum = 0;
    size_t count = 0;
    for (size_t i = 0; i < ref.values().size(); ++i) {
      if (std::abs(ref.values()[i]) <= threshold) continue;
      double var = 0;
      for (const Image& r : runs) var += std::pow(r.values()[i] - mean.values()[i], 2);
      sum += std::sqrt(var / (runs.size() - 1));
      ++count;
    }
    s.std_rel = sum / double(count) / m;
  }
  return s;
}

}  // namespace vg
