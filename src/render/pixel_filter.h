#pragma once
// The Gaussian pixel filter, made smooth at its radius: f(x) = max(0, g(x) - g(r)) per axis with g a Gaussian
// of standard deviation σ (the filter value reaches zero at r, so it has no jump). Sampled by importance
// (filter importance sampling) through a piecewise-linear table; each sample carries f(x)/p(x)/∫f, which is
// close to 1 and exact in expectation.
#include <cmath>
#include <cstdint>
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
    return exp(-x * x * T(inv_two_var_)) - T(g_radius_);
  }
  template <class T>
  T eval_normalized(const T& dx, const T& dy) const {
    return eval_1d(dx) * eval_1d(dy) * T(inv_integral2_);
  }
  /// 1 / (∫f)²: eval_normalized(dx, dy) = eval_1d(dx) · eval_1d(dy) · inv_integral2().
  double inv_integral2() const { return inv_integral2_; }
  /// The 2-D filter normalised to integrate to 1.
  double eval_normalized(double dx, double dy) const { return eval_1d(dx) * eval_1d(dy) * inv_integral2_; }

  struct Sample {
    double dx, dy;  ///< offset from the pixel centre, in pixels
    double weight;  ///< eval_normalized / pdf
  };
  Sample sample(double u1, double u2) const;
  /// sample()'s offset alone, without its weight (two exps and a division fewer): for rays that only
  /// probe the footprint, as reparam's auxiliary camera rays do.
  void sample_offset(double u1, double u2, double& dx, double& dy) const;
  /// pdf of one axis (per unit offset).
  double pdf_1d(double x) const;

 private:
  /// One axis' offset for u, and the sampling density there times table_integral_.
  double sample_1d(double u, double& density) const;
  double stddev_, radius_, integral_ = 0;
  double inv_two_var_ = 0, g_radius_ = 0, inv_integral2_ = 0;  // 1/(2σ²), g(r), 1/(∫f)²
  double table_integral_ = 0, width_ = 0;
  double weight_scale_ = 0;  // table_integral_² / (∫f)²
  // eval_1d at bins + 1 nodes over [-r, r] and the CDF of its linear interpolation.
  std::vector<double> node_, cdf_;
  // Per bin, all that sampling it reads, in one place (one cache line or two, not five arrays): where its
  // mass starts, 1 / its mass, the density at its ends a and b, and 1 / (b - a) (0 where the bin is flat,
  // so the inversion is linear).
  struct Bin {
    double cdf, inv_mass, a, b, inv_slope;
  };
  std::vector<Bin> bins_;
  // For u in [j/G, (j+1)/G), the first bin whose mass reaches past j/G.
  std::vector<uint16_t> guide_;
};

}  // namespace vg
