#include "render/pixel_filter.h"

#include <algorithm>
#include <cmath>

namespace vg {

PixelFilter::PixelFilter(double stddev, double radius, int bins) : stddev_(stddev), radius_(radius) {
  // Tabulate the integral of the profile per bin (Simpson's rule, fine enough that f/p stays near 1).
  cdf_.assign(bins + 1, 0.0);
  bin_pdf_.assign(bins, 0.0);
  const double width = 2 * radius_ / bins;
  for (int i = 0; i < bins; ++i) {
    double a = -radius_ + i * width, b = a + width;
    double mass = width / 6 * (eval_1d(a) + 4 * eval_1d((a + b) / 2) + eval_1d(b));
    cdf_[i + 1] = cdf_[i] + mass;
  }
  integral_ = cdf_.back();
  for (int i = 0; i < bins; ++i) bin_pdf_[i] = (cdf_[i + 1] - cdf_[i]) / integral_ / width;
  for (double& c : cdf_) c /= integral_;
  cdf_.back() = 1.0;
}

double PixelFilter::eval_1d(double x) const {
  if (std::abs(x) >= radius_) return 0.0;
  auto g = [&](double t) { return std::exp(-t * t / (2 * stddev_ * stddev_)); };
  return std::max(0.0, g(x) - g(radius_));
}

double PixelFilter::pdf_1d(double x) const {
  if (std::abs(x) >= radius_) return 0.0;
  const int bins = int(bin_pdf_.size());
  int i = std::min(bins - 1, int((x + radius_) / (2 * radius_) * bins));
  return bin_pdf_[i];
}

double PixelFilter::sample_1d(double u, double& pdf) const {
  const int bins = int(bin_pdf_.size());
  int i = int(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin()) - 1;
  i = std::clamp(i, 0, bins - 1);
  while (i < bins - 1 && bin_pdf_[i] == 0) ++i;
  double t = (u - cdf_[i]) / std::max(cdf_[i + 1] - cdf_[i], 1e-300);
  pdf = bin_pdf_[i];
  const double width = 2 * radius_ / bins;
  return -radius_ + (i + std::clamp(t, 0.0, 1.0)) * width;
}

PixelFilter::Sample PixelFilter::sample(double u1, double u2) const {
  double px, py;
  Sample s;
  s.dx = sample_1d(u1, px);
  s.dy = sample_1d(u2, py);
  s.weight = eval_normalized(s.dx, s.dy) / (px * py);
  return s;
}

}  // namespace vg
