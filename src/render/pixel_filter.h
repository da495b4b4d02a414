#pragma once
// The Gaussian pixel filter, made smooth at its radius: f(x) = max(0, g(x) - g(r)) per axis with g a Gaussian
// of standard deviation σ (the filter value reaches zero at r, so it has no jump). Sampled by importance
// (filter importance sampling) through a piecewise-linear table; each sample carries f(x)/p(x)/∫f, which is
// close to 1 and exact in expectation.
#include <cmath>
#include <vector>

#include "core/vec3.h"

namespace vg {

class PixelFilter {
 public:
  PixelFilter(double stddev, double radius, int bins = 256);

  double radius() const { return radius_; }
  /// The 1-D filter profile.
  double eval_1d(double x) const;
  /// eval_1d in T (for the filter ratio of the reparameterized pixel integral).
  template <class T>
  T eval_1d(const T& x) const {
    if (std::abs(value(x)) >= radius_) return T(0.0);
    return exp(-x * x * T(1.0 / (2 * stddev_ * stddev_))) -
           T(std::exp(-radius_ * radius_ / (2 * stddev_ * stddev_)));
  }
  template <class T>
  T eval_normalized(const T& dx, const T& dy) const {
    return eval_1d(dx) * eval_1d(dy) * T(1.0 / (integral_ * integral_));
  }
  /// The 2-D filter normalised to integrate to 1.
  double eval_normalized(double dx, double dy) const {
    return eval_1d(dx) * eval_1d(dy) / (integral_ * integral_);
  }

  struct Sample {
    double dx, dy;  ///< offset from the pixel centre, in pixels
    double weight;  ///< eval_normalized / pdf
  };
  Sample sample(double u1, double u2) const;
  /// pdf of one axis (per unit offset).
  double pdf_1d(double x) const;

 private:
  double sample_1d(double u, double& pdf) const;
  double stddev_, radius_, integral_ = 0;
  double table_integral_ = 0;
  // eval_1d at bins + 1 nodes over [-r, r], the CDF of its linear interpolation, and a guide into the CDF.
  std::vector<double> node_, cdf_;
  std::vector<int> guide_;
};

}  // namespace vg
