#pragma once
// The contributions of one path (Eq. 27: r = Σ_l f_l W_l) and their cross-combination over a pair of
// correlated paths (Eq. 28). W_l, the product of the reparameterization weights of every integral the
// contribution went through, is 1 at θ₀ and E[∂W_l/∂θ] = 0, so each path's W-derivative, times the other
// path's (independent) f, is a zero-mean control variate.
#include <vector>

#include "core/vec3.h"

namespace vg {

template <class T>
struct Contribution {
  Vec3<T> f;  ///< throughput × emitted radiance × MIS weight (everything but W)
  T W{1.0};   ///< product of the reparameterization weights
};

/// Slot l of a path: slot (depth, 0) is the emission found at vertex `depth`, slot (depth, 1 + k) the k-th
/// next-event sample taken there. Both paths of a pair use the same layout, so slots correspond.
template <class T>
class PathContributions {
 public:
  PathContributions(int max_depth, int light_samples)
      : per_depth_(1 + light_samples), slots_(size_t(max_depth + 1) * (1 + light_samples)) {}
  Contribution<T>& emission(int depth) { return slots_[size_t(depth) * per_depth_]; }
  Contribution<T>& light_sample(int depth, int k) { return slots_[size_t(depth) * per_depth_ + 1 + k]; }
  const std::vector<Contribution<T>>& slots() const { return slots_; }
  /// When a path ends, every slot it did not reach keeps the weight accumulated so far: the other path's
  /// control variate multiplies ∂W of every slot, so W must be defined for every realisation of this path.
  void end_at(int depth, int first_light_sample_not_taken, const T& W) {
    for (size_t i = size_t(depth) * per_depth_ + 1 + first_light_sample_not_taken; i < slots_.size(); ++i)
      slots_[i].W = W;
  }
  int light_samples() const { return per_depth_ - 1; }
  /// A term of the path's derivative alone (zero value), outside the slots and their control variates.
  void add_derivative(const Vec3<T>& d) { derivative_ += d; }
  const Vec3<T>& derivative() const { return derivative_; }

 private:
  int per_depth_;
  std::vector<Contribution<T>> slots_;
  Vec3<T> derivative_;
};

/// f is exactly zero: value and every derivative component.
template <class T>
bool is_zero(const Vec3<T>& f) {
  return value(f.x) == 0 && value(f.y) == 0 && value(f.z) == 0 && !has_derivative(f);
}

/// Eq. 28: ½ Σ_l [f0 W0 − f1 (W0 − W0(θ₀))] + ½ Σ_l [f1 W1 − f0 (W1 − W1(θ₀))]. The primal is the mean of the
/// two paths; without control variates the derivative is too. For next-event slots the control's f is the
/// other path's mean over its light samples at that depth: as independent of this path's own numbers as
/// one sample (so the control keeps its zero mean), closer to this slot's expectation (so it cancels more).
template <class T>
Vec3<T> combine_pair(const PathContributions<T>& a, const PathContributions<T>& b, bool control_variates) {
  Vec3<T> r = a.derivative() + b.derivative();
  const int per_depth = 1 + a.light_samples();
  Vec3d mean0, mean1;  // the light samples' mean f at the current depth, for its next-event slots
  for (size_t l = 0; l < a.slots().size(); ++l) {
    const Contribution<T>& c0 = a.slots()[l];
    const Contribution<T>& c1 = b.slots()[l];
    // Terms that are exact zeros are skipped: f = 0 (slots a path did not fill, occluded light samples) and
    // control variates of a W without derivative (integrals that rotated nothing).
    if (!is_zero(c0.f)) r += c0.f * c0.W;
    if (!is_zero(c1.f)) r += c1.f * c1.W;
    if (!control_variates) continue;
    Vec3d f0 = value(c0.f), f1 = value(c1.f);
    if (l % per_depth == 1) {  // the depth's first next-event slot: its mean, once for all of them
      mean0 = mean1 = Vec3d(0.0);
      for (int k = 0; k < a.light_samples(); ++k)
        mean0 += value(a.slots()[l + k].f), mean1 += value(b.slots()[l + k].f);
      mean0 = mean0 / double(a.light_samples()), mean1 = mean1 / double(a.light_samples());
    }
    if (l % per_depth != 0) f0 = mean0, f1 = mean1;
    if (has_derivative(c0.W)) r -= Vec3<T>(f1) * (c0.W - detach(c0.W));
    if (has_derivative(c1.W)) r -= Vec3<T>(f0) * (c1.W - detach(c1.W));
  }
  return r * T(0.5);
}

}  // namespace vg
