#include "render/pixel_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vg {

PixelFilter::PixelFilter(const FilterSpec& spec, int bins)
    : type_(spec.type), stddev_(spec.stddev), radius_(spec.radius) {
  switch (type_) {
    case FilterType::kBox:
      integral_ = table_integral_ = 2 * radius_;
      break;
    case FilterType::kTent:
      integral_ = table_integral_ = radius_;
      break;
    case FilterType::kGaussian:
      inv_two_var_ = 1 / (2 * stddev_ * stddev_);
      g_radius_ = std::exp(-radius_ * radius_ * inv_two_var_);
      build_table(bins);
      break;
  }
  inv_integral2_ = 1 / (integral_ * integral_);
  weight_scale_ = table_integral_ * table_integral_ * inv_integral2_;
}

PixelFilter::PixelFilter(double stddev, double radius, int bins)
    : PixelFilter(FilterSpec{FilterType::kGaussian, radius, stddev}, bins) {}

void PixelFilter::build_table(int bins) {
  // The sampling density interpolates the profile linearly between bins+1 nodes. The profile itself falls
  // linearly to zero at ±r, so f/p stays close to 1 up to the border, where a piecewise-constant table would
  // swing between 0 and 2.
  const double width = 2 * radius_ / bins;
  width_ = width;
  node_.assign(bins + 1, 0.0);
  for (int j = 0; j <= bins; ++j) node_[j] = eval_1d(-radius_ + j * width);
  cdf_.assign(bins + 1, 0.0);
  integral_ = 0;
  for (int i = 0; i < bins; ++i) {
    const double a = -radius_ + i * width, b = a + width;
    cdf_[i + 1] = cdf_[i] + width * 0.5 * (node_[i] + node_[i + 1]);
    integral_ += width / 6 * (eval_1d(a) + 4 * eval_1d((a + b) / 2) + eval_1d(b));  // Simpson: ∫ f
  }
  table_integral_ = cdf_.back();
  for (double& c : cdf_) c /= table_integral_;
  cdf_.back() = 1.0;
  bins_.assign(bins, Bin{});
  for (int i = 0; i < bins; ++i) {
    Bin& bin = bins_[i];
    bin.cdf = cdf_[i];
    bin.inv_mass = 1 / std::max(cdf_[i + 1] - cdf_[i], 1e-300);
    bin.a = node_[i], bin.b = node_[i + 1];
    if (std::abs(bin.b - bin.a) > 1e-12 * (bin.a + bin.b)) bin.inv_slope = 1 / (bin.b - bin.a);
  }
  // Guide table: the bin search starts at guide_[j] for u in [j/G, (j+1)/G). With 16 entries per bin the
  // search rarely steps at all, so its branch is rarely mispredicted (it was the filter's largest cost).
  if (bins > 65535) throw std::invalid_argument("PixelFilter: at most 65535 bins");
  const int G = 16 * bins;
  guide_.assign(G + 1, 0);
  int i = 0;
  for (int j = 0; j <= G; ++j) {
    while (i < bins - 1 && cdf_[i + 1] <= double(j) / G) ++i;
    guide_[j] = uint16_t(i);
  }
}

double PixelFilter::eval_1d(double x) const {
  if (std::abs(x) >= radius_) return 0.0;
  switch (type_) {
    case FilterType::kBox:
      return 1.0;
    case FilterType::kTent:
      return 1.0 - std::abs(x) / radius_;
    case FilterType::kGaussian:
      break;
  }
  return std::max(0.0, std::exp(-x * x * inv_two_var_) - g_radius_);
}

double PixelFilter::border_slope() const {
  switch (type_) {
    case FilterType::kBox:
      return std::numeric_limits<double>::infinity();
    case FilterType::kTent:
      return 1 / (radius_ * integral_);
    case FilterType::kGaussian:
      break;
  }
  return radius_ / (stddev_ * stddev_) * g_radius_ / integral_;  // |g′(r)| / ∫f
}

double PixelFilter::pdf_1d(double x) const {
  if (std::abs(x) >= radius_) return 0.0;
  if (type_ != FilterType::kGaussian) return eval_1d(x) / integral_;
  const int bins = int(node_.size()) - 1;
  const double pos = (x + radius_) / (2 * radius_) * bins;
  const int i = std::min(bins - 1, int(pos));
  const double t = pos - i;
  return ((1 - t) * node_[i] + t * node_[i + 1]) / table_integral_;
}

double PixelFilter::sample_1d(double u, double& density) const {
  if (type_ == FilterType::kBox) {
    density = 1.0;
    return (2 * u - 1) * radius_;
  }
  if (type_ == FilterType::kTent) {  // the inverse of the tent's CDF, one half at a time
    const double x = u < 0.5 ? radius_ * (std::sqrt(2 * u) - 1) : radius_ * (1 - std::sqrt(2 * (1 - u)));
    density = 1.0 - std::abs(x) / radius_;
    return x;
  }
  const int last = int(bins_.size()) - 1;
  int i = guide_[std::min(int(guide_.size()) - 1, int(u * double(guide_.size() - 1)))];
  // Step to the bin holding u: the first whose CDF at its end exceeds u (never a bin without mass).
  while (i < last && bins_[i + 1].cdf <= u) ++i;
  const Bin& bin = bins_[i];
  const double m = std::clamp((u - bin.cdf) * bin.inv_mass, 0.0, 1.0);
  // Invert the mass of a linear density a (1 - t) + b t on [0, 1]: (b - a) t² / 2 + a t = m (a + b) / 2.
  const double a = bin.a, b = bin.b;
  double t = m;
  if (bin.inv_slope != 0) t = (std::sqrt(std::max(0.0, a * a + (b - a) * m * (a + b))) - a) * bin.inv_slope;
  t = std::clamp(t, 0.0, 1.0);
  density = (1 - t) * a + t * b;  // the pdf times table_integral_
  return -radius_ + (i + t) * width_;
}

void PixelFilter::sample_offset(double u1, double u2, double& dx, double& dy) const {
  double density;
  dx = sample_1d(u1, density);
  dy = sample_1d(u2, density);
}

PixelFilter::Sample PixelFilter::sample(double u1, double u2) const {
  double dens_x, dens_y;
  Sample s;
  s.dx = sample_1d(u1, dens_x);
  s.dy = sample_1d(u2, dens_y);
  // f(dx) f(dy) / (∫f)² over pdf(dx) pdf(dy), with one division; 1 where the sampling is exact.
  s.weight = type_ == FilterType::kGaussian
                 ? eval_1d(s.dx) * eval_1d(s.dy) * weight_scale_ / (dens_x * dens_y)
                 : 1.0;
  return s;
}

}  // namespace vg
