#pragma once
// The pixel filter, separable, f(x) f(y), of one of three profiles (FilterSpec): box (1 on a pixel's width),
// tent (1 − |x|/r), and the Gaussian made continuous at its radius, f(x) = max(0, g(x) − g(r)) with g a
// Gaussian of standard deviation σ. Sampled by importance (filter importance sampling): box and tent exactly
// (each sample's weight f/p/∫f is 1), the Gaussian through a piecewise-linear table (the weight is close to 1
// and exact in expectation).
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/scalar.h"
#include "core/vec3.h"
#include "scene/scene.h"

namespace vg {

class PixelFilter {
 public:
  explicit PixelFilter(const FilterSpec& spec, int bins = 256);
  /// The Gaussian of standard deviation `stddev`, zero from `radius` on.
  PixelFilter(double stddev, double radius, int bins = 256);

  FilterType type() const { return type_; }
  double radius() const { return radius_; }
  /// The 1-D filter profile.
  double eval_1d(double x) const;
  /// eval_1d in T (for the filter ratio of the reparameterized pixel integral).
  template <class T>
  T eval_1d(const T& x) const {
    if (std::abs(value(x)) >= radius_) return T(0.0);
    switch (type_) {
      case FilterType::kBox:
        return T(1.0);
      case FilterType::kTent:
        return T(1.0) - abs(x) * T(1 / radius_);
      case FilterType::kGaussian:
        break;
    }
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
  /// |f′| where the profile reaches zero, over ∫f (per pixel²; infinite for the box, which jumps there).
  /// Reparameterized, a film sample x ~ f contributes ∇f(x) · v / f(x) to its weight's derivative, which
  /// grows like 1 / (r − |x|) at the radius: the estimate's variance diverges logarithmically, with this
  /// factor.
  double border_slope() const;

 private:
  /// One axis' offset for u, and the sampling density there times table_integral_ (box and tent: the
  /// profile itself, which they sample exactly).
  double sample_1d(double u, double& density) const;
  /// The Gaussian's sampling table.
  void build_table(int bins);
  FilterType type_;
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
