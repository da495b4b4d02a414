#pragma once
// The adjoint pass's accumulation: g_k = Σ_pixels A(pixel) · ∂I(pixel)/∂θ_k, made from Sparse samples as they
// are computed (docs/design.md § Adjoint gradients). Each part of a render (a tile, a chunk of edge samples)
// sums its samples' partials into a dense per-thread scratch and leaves them as a short sorted list; the
// parts are added in part order, so the gradient is bitwise the same for any thread count.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <utility>
#include <vector>

#include "core/image.h"
#include "core/scalar.h"
#include "core/vec3.h"

namespace vg {

/// What an adjoint pass is asked for: A = ∂L/∂I (the camera's size, RGB) and the request's parameter count;
/// for a pass in Reverse, the partials of the leaves its samples read.
struct AdjointTarget {
  const Image* adjoint = nullptr;
  size_t params = 0;
  const ReverseLeaves* leaves = nullptr;
};

/// Where a boundary pass of the adjoint request adds its terms: the target, and the gradient to add into.
struct AdjointSink {
  AdjointTarget target;
  std::vector<double>* gradient = nullptr;
};

/// A part's sum: (parameter index, Σ) in increasing index.
using GradientPart = std::vector<std::pair<uint32_t, double>>;

/// A dense sum over the request's parameters that remembers which it touched (one per thread).
class GradientScratch {
 public:
  void add(uint32_t k, double v) {
    if (sum_.size() <= k)
      sum_.resize(std::max<size_t>(k + 1, 2 * sum_.size()), 0.0), seen_.resize(sum_.size(), 0);
    if (!seen_[k]) seen_[k] = 1, touched_.push_back(k);
    sum_[k] += v;
  }
  /// Empties the scratch (a part's first step: a part that threw leaves its sums behind).
  void clear() { take(); }
  /// The sums so far as a sorted part, leaving the scratch empty.
  GradientPart take() {
    std::sort(touched_.begin(), touched_.end());
    GradientPart part;
    part.reserve(touched_.size());
    for (uint32_t k : touched_) part.push_back({k, sum_[k]}), sum_[k] = 0, seen_[k] = 0;
    touched_.clear();
    return part;
  }
  /// This thread's scratch.
  static GradientScratch& local() {
    thread_local GradientScratch scratch;
    return scratch;
  }

 private:
  std::vector<double> sum_;
  std::vector<char> seen_;
  std::vector<uint32_t> touched_;
};

/// The parts of one render, each written by one task, added in part order.
class GradientParts {
 public:
  explicit GradientParts(size_t parts) : parts_(parts) {}
  void set(size_t part, GradientPart&& sums) { parts_[part] = std::move(sums); }
  /// Σ over parts, in part order, times scale, into g.
  void add_to(std::vector<double>& g, double scale) const {
    for (const GradientPart& part : parts_)
      for (const auto& [k, v] : part) g[k] += v * scale;
  }

 private:
  std::vector<GradientPart> parts_;
};

/// Counts, per parameter, the samples whose partial was not finite (dropped from that parameter only).
class NonfiniteCounts {
 public:
  explicit NonfiniteCounts(size_t params) : counts_(params, 0) {}
  void add(uint32_t k) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_[k];
  }
  const std::vector<uint64_t>& counts() const { return counts_; }

 private:
  std::mutex mutex_;
  std::vector<uint64_t> counts_;
};

/// Adds ⟨a, ∂c/∂θ_k⟩ for every parameter k that c's channels carry, into scratch (the three
/// channels' partials merged by index); a k whose partials are not finite is counted in nonfinite instead.
inline void add_weighted_partials(const Vec3<Sparse>& c, const Color& a, GradientScratch& scratch,
                                  NonfiniteCounts& nonfinite) {
  const Sparse::Partials* ch[3] = {&c.x.v, &c.y.v, &c.z.v};
  size_t at[3] = {0, 0, 0};
  while (true) {
    uint32_t k = UINT32_MAX;
    for (int i = 0; i < 3; ++i)
      if (at[i] < ch[i]->size()) k = std::min(k, (*ch[i])[at[i]].index);
    if (k == UINT32_MAX) return;
    double d[3] = {0, 0, 0};
    for (int i = 0; i < 3; ++i)
      if (at[i] < ch[i]->size() && (*ch[i])[at[i]].index == k) d[i] = (*ch[i])[at[i]++].d;
    if (std::isfinite(d[0]) && std::isfinite(d[1]) && std::isfinite(d[2]))
      scratch.add(k, a.x * d[0] + a.y * d[1] + a.z * d[2]);
    else
      nonfinite.add(k);
  }
}

/// The same for a sample c computed in Reverse on `tape` (core/reverse_scalar.h): one backward sweep from
/// c's channels seeded with a gives each leaf's ⟨a, ∂c/∂leaf⟩, which its partials carry to the parameters.
/// A parameter whose sum is not finite is counted in nonfinite instead of added (this sample only).
void add_weighted_reverse(const Vec3<Reverse>& c, const Color& a, const ReverseTape& tape,
                          const ReverseLeaves& leaves, GradientScratch& scratch, NonfiniteCounts& nonfinite);

/// This thread's tape, reused from sample to sample.
ReverseTape& local_tape();

/// Σ_pixels ⟨A, J_k⟩ for forward gradient images J_k: what the adjoint pass computes, from the forward one
/// (the exactness tests' reference and fd's adjoint).
inline double contract(const Image& adjoint, const Image& jacobian) {
  const std::vector<double>&a = adjoint.values(), &j = jacobian.values();
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += a[i] * j[i];
  return sum;
}

/// The L2 loss ‖I − T‖² / (H·W·3) of an image against a target of its size, and its adjoint ∂L/∂I.
struct L2Loss {
  double loss = 0;
  Image adjoint;
};
inline L2Loss l2_loss(const Image& image, const Image& target) {
  L2Loss out;
  out.adjoint = Image(image.width(), image.height());
  const std::vector<double>&i = image.values(), &t = target.values();
  const double n = double(i.size());
  for (size_t k = 0; k < i.size(); ++k) {
    const double r = i[k] - t[k];
    out.loss += r * r / n;
    out.adjoint.values()[k] = 2 * r / n;
  }
  return out;
}

}  // namespace vg
