// The backward sweep of a Reverse sample, and Reverse arithmetic outside samples (core/reverse_scalar.h,
// render/adjoint.h).
#include <cmath>
#include <vector>

#include "render/adjoint.h"

namespace vg {

namespace {

// A dense sum over indices that remembers which it touched, emptied as it is read.
class TouchedSums {
 public:
  void add(size_t i, double v) {
    if (sum_.size() <= i) sum_.resize(std::max(i + 1, 2 * sum_.size()), 0.0), seen_.resize(sum_.size(), 0);
    if (!seen_[i]) seen_[i] = 1, touched_.push_back(uint32_t(i));
    sum_[i] += v;
  }
  /// f(i, sum) for each touched i, in the order first touched; then empty.
  template <class F>
  void drain(F&& f) {
    for (uint32_t i : touched_) {
      f(i, sum_[i]);
      sum_[i] = 0, seen_[i] = 0;
    }
    touched_.clear();
  }

 private:
  std::vector<double> sum_;
  std::vector<char> seen_;
  std::vector<uint32_t> touched_;
};

struct SweepBuffers {
  std::vector<double> node;  // adjoint of each tape node
  TouchedSums leaf, param;
};

SweepBuffers& buffers() {
  thread_local SweepBuffers b;
  return b;
}

}  // namespace

Reverse record_unary(const Reverse& x, double value, double slope) {
  if (ReverseTape* tape = reverse_detail::context().tape) [[likely]] {
    tape->nodes.push_back({{x.id, -1}, {slope, 0}});
    return Reverse::with_id(value, int32_t(tape->nodes.size() - 1));
  }
  Sparse::Partials p = Reverse::partials_of(x);
  for (Partial& q : p) q.d *= slope;
  return Reverse::with_id(value, Reverse::leaf_id(Reverse::building().add(std::move(p))));
}

Reverse record_binary(const Reverse& x, const Reverse& y, double value, double wx, double wy) {
  if (ReverseTape* tape = reverse_detail::context().tape) [[likely]] {
    tape->nodes.push_back({{x.id, y.id}, {wx, wy}});
    return Reverse::with_id(value, int32_t(tape->nodes.size() - 1));
  }
  return Reverse::with_id(value, Reverse::leaf_id(Reverse::building().add(
                                     combine(wx, Reverse::partials_of(x), wy, Reverse::partials_of(y)))));
}

ReverseTape& local_tape() {
  thread_local ReverseTape tape;
  return tape;
}

void add_weighted_reverse(const Vec3<Reverse>& c, const Color& a, const ReverseTape& tape,
                          const ReverseLeaves& leaves, GradientScratch& scratch, NonfiniteCounts& nonfinite) {
  SweepBuffers& b = buffers();
  const std::vector<TapeNode>& nodes = tape.nodes;
  std::vector<double>& g = b.node;
  g.assign(nodes.size(), 0.0);
  auto add = [&](int32_t id, double v) {
    if (id >= 0)
      g[size_t(id)] += v;
    else if (id <= -2)
      b.leaf.add(size_t(-2 - id), v);
  };
  // A channel of zero weight is not seeded: its derivative does not enter the loss (not even as 0 · NaN).
  if (a.x != 0) add(c.x.id, a.x);
  if (a.y != 0) add(c.y.id, a.y);
  if (a.z != 0) add(c.z.id, a.z);
  for (size_t n = nodes.size(); n-- > 0;) {
    const double gn = g[n];
    if (gn == 0) continue;  // nothing of the loss flows through this node (or not from this sample)
    const TapeNode& t = nodes[n];
    add(t.p[0], t.w[0] * gn);
    add(t.p[1], t.w[1] * gn);
  }
  b.leaf.drain([&](uint32_t leaf, double gl) {
    for (const Partial& p : leaves[leaf]) b.param.add(p.index, gl * p.d);
  });
  b.param.drain([&](uint32_t k, double v) {
    if (std::isfinite(v))
      scratch.add(k, v);
    else
      nonfinite.add(k);
  });
}

}  // namespace vg
