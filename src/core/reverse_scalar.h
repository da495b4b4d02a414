#pragma once
// Reverse: a scalar that records each sample's arithmetic on a per-thread tape, for the adjoint pass of
// naive, reparam and edge's interior term (docs/design.md § Adjoint gradients). Sparse carries every partial
// of every intermediate value forward: in reparam a rotation built from auxiliary hits on several triangles
// carries the partials of all their displacement controls into every later product, and its lists' merges and
// allocations were 72 % of a step. A Reverse value is its number and the id of the tape node that made it; an
// operation records its operands' ids and its two local slopes (the same slopes Sparse's operations use, so
// the chain rule is the same, only summed in the other order). At the end of a sample one backward sweep
// seeded with the pixel's adjoint gives ⟨A, ∂c/∂x⟩ for every value x the sample read from the scene state;
// those values ("leaves") keep their Sparse partials with respect to the request's parameters, and the
// sweep's leaf adjoints are chained through them (render/adjoint_reverse.cpp). The cost of a sample is then a
// constant per operation instead of a merge of lists.
//
// Values computed outside any sample (the scene state, what a tracer precomputes from it) are leaves
// themselves: their partials are computed with Sparse's arithmetic and kept in the ReverseLeaves being built
// on that thread. An operation on non-constant values with neither a tape nor a leaf table on the thread is a
// logic error.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/sparse_scalar.h"

namespace vg {

/// The Sparse partials of the values made outside samples, by leaf index.
class ReverseLeaves {
 public:
  /// A leaf with these partials; -1 (a constant) when every partial is zero.
  int32_t add(Sparse::Partials&& partials) {
    bool any = false;
    for (const Partial& p : partials) any = any || p.d != 0;
    if (!any) return -1;
    leaves_.push_back(std::move(partials));
    return int32_t(leaves_.size() - 1);
  }
  const Sparse::Partials& operator[](size_t leaf) const { return leaves_[leaf]; }
  size_t size() const { return leaves_.size(); }

 private:
  std::vector<Sparse::Partials> leaves_;
};

/// One recorded operation: value = f(operands), with ∂value/∂operand_i = w[i] (operand −1: none).
struct TapeNode {
  int32_t p[2];
  double w[2];
};

/// A thread's record of the pixel being computed: a prefix that its samples share (what an integral computes
/// once per pixel and caches, such as reparam's pixel probes), then the current sample's operations.
struct ReverseTape {
  std::vector<TapeNode> nodes;
  size_t shared = 0;   ///< nodes [0, shared) outlive the sample: the pixel's cached values
  uint64_t pixel = 0;  ///< counts the pixels begun: a cache of values on the tape is valid within one
  /// A new pixel: nothing on the tape is valid any more.
  void begin_pixel() { nodes.clear(), shared = 0, ++pixel; }
  /// A new sample of the pixel: its cached values stay.
  void begin_sample() { nodes.resize(shared); }
  /// Everything recorded so far outlives the sample (call once the pixel's cached values are computed).
  void share_so_far() { shared = nodes.size(); }
};

namespace reverse_detail {
/// What Reverse arithmetic on this thread records into (trivially destructible: a cheap thread-local).
struct ThreadContext {
  ReverseTape* tape = nullptr;        ///< inside a sample
  ReverseLeaves* building = nullptr;  ///< outside samples, while a state for an adjoint pass is made
};
inline ThreadContext& context() {
  thread_local ThreadContext c;
  return c;
}
}  // namespace reverse_detail

/// The tape this thread records into, if it is inside a sample.
inline ReverseTape* recording_tape() { return reverse_detail::context().tape; }

/// Points one of this thread's ThreadContext pointers at a value for the scope's lifetime, then restores it.
template <class V, V* reverse_detail::ThreadContext::*kMember>
class ReverseScope {
 public:
  explicit ReverseScope(V& v) : saved_(reverse_detail::context().*kMember) {
    reverse_detail::context().*kMember = &v;
  }
  ~ReverseScope() { reverse_detail::context().*kMember = saved_; }
  ReverseScope(const ReverseScope&) = delete;
  ReverseScope& operator=(const ReverseScope&) = delete;

 private:
  V* saved_;
};
/// Makes leaves into the table on this thread (values computed outside samples).
using ReverseLeafScope = ReverseScope<ReverseLeaves, &reverse_detail::ThreadContext::building>;
/// Records Reverse arithmetic on this thread into the tape (a tile of samples).
using ReverseTapeScope = ReverseScope<ReverseTape, &reverse_detail::ThreadContext::tape>;

class Reverse {
 public:
  double a = 0;     ///< the value (named as Jet's)
  int32_t id = -1;  ///< −1: a constant; ≥ 0: tape node; ≤ −2: leaf −2 − id

  Reverse() = default;
  explicit Reverse(double value) : a(value) {}
  /// θ itself in slot k: a leaf (outside samples only).
  Reverse(double value, int k) : a(value) {
    Sparse::Partials p;
    p.push_back({uint32_t(k), 1.0});
    id = leaf_id(building().add(std::move(p)));
  }
  /// A Sparse value made a leaf of the table being built (its partials copied, or moved from an rvalue).
  static Reverse from_sparse(const Sparse& x) { return from_sparse(Sparse(x)); }
  static Reverse from_sparse(Sparse&& x) {
    Reverse r(x.a);
    if (!x.v.empty()) r.id = leaf_id(building().add(std::move(x.v)));
    return r;
  }
  static Reverse with_id(double value, int32_t id) {
    Reverse r(value);
    r.id = id;
    return r;
  }
  bool constant() const { return id == -1; }
  bool is_leaf() const { return id <= -2; }
  size_t leaf() const { return size_t(-2 - id); }

  Reverse& operator+=(const Reverse& o);
  Reverse& operator-=(const Reverse& o);
  Reverse& operator*=(const Reverse& o);
  Reverse& operator/=(const Reverse& o);
  Reverse& operator+=(double s) {
    a += s;
    return *this;
  }
  Reverse& operator-=(double s) {
    a -= s;
    return *this;
  }
  Reverse& operator*=(double s);
  Reverse& operator/=(double s) { return *this *= 1.0 / s; }

  static int32_t leaf_id(int32_t leaf) { return leaf < 0 ? -1 : -2 - leaf; }
  static ReverseLeaves& building() {
    ReverseLeaves* b = reverse_detail::context().building;
    if (!b) throw std::logic_error("Reverse: a value outside samples, with no leaf table being built");
    return *b;
  }
  /// x's partials, for an x computed outside samples (a leaf or a constant).
  static Sparse::Partials partials_of(const Reverse& x) {
    if (x.constant()) return {};
    if (!x.is_leaf()) throw std::logic_error("Reverse: a tape value used outside its sample");
    return building()[x.leaf()];
  }
};

// The primitives' recording half (render/adjoint_reverse.cpp): a tape node inside a sample, else a new leaf
// from Sparse arithmetic on the operands' partials. Out of line: most operations of a sample are on
// constants, and their fast path should stay small enough to inline.
Reverse record_unary(const Reverse& x, double value, double slope);
Reverse record_binary(const Reverse& x, const Reverse& y, double value, double wx, double wy);

/// The value `value` whose derivative is slope · x' (the primitive of every one-operand function).
[[gnu::always_inline]] inline Reverse unary(const Reverse& x, double value, double slope) {
  if (x.constant() || slope == 0) return Reverse(value);
  if (slope == 1) return Reverse::with_id(value, x.id);  // x + c: the same tangent as x
  return record_unary(x, value, slope);
}

/// The value `value` whose derivative is wx · x' + wy · y' (the primitive of every two-operand function).
[[gnu::always_inline]] inline Reverse binary(const Reverse& x, const Reverse& y, double value, double wx,
                                             double wy) {
  if ((x.id & y.id) == -1) return Reverse(value);  // both constants (−1 is the only id with every bit set)
  if (y.constant() || wy == 0) return unary(x, value, wx);
  if (x.constant() || wx == 0) return unary(y, value, wy);
  return record_binary(x, y, value, wx, wy);
}

inline Reverse operator+(const Reverse& x) { return x; }
inline Reverse operator-(const Reverse& x) { return unary(x, -x.a, -1.0); }
// The two-operand operators are always inlined: GCC kept out-of-line copies, and the calls to operator* alone
// were 9.7 % of a reparam step's time (with the four inlined, a fig8_apple step took 4–5 % less).
[[gnu::always_inline]] inline Reverse operator+(const Reverse& x, const Reverse& y) {
  return binary(x, y, x.a + y.a, 1.0, 1.0);
}
[[gnu::always_inline]] inline Reverse operator-(const Reverse& x, const Reverse& y) {
  return binary(x, y, x.a - y.a, 1.0, -1.0);
}
[[gnu::always_inline]] inline Reverse operator*(const Reverse& x, const Reverse& y) {
  return binary(x, y, x.a * y.a, y.a, x.a);
}
// As Jet: (x/y)' = (x' − (x/y) y') / y.
[[gnu::always_inline]] inline Reverse operator/(const Reverse& x, const Reverse& y) {
  const double inv = 1.0 / y.a, q = x.a * inv;
  return binary(x, y, q, inv, -q * inv);
}
inline Reverse operator+(const Reverse& x, double s) { return unary(x, x.a + s, 1.0); }
inline Reverse operator+(double s, const Reverse& x) { return unary(x, s + x.a, 1.0); }
inline Reverse operator-(const Reverse& x, double s) { return unary(x, x.a - s, 1.0); }
inline Reverse operator-(double s, const Reverse& x) { return unary(x, s - x.a, -1.0); }
inline Reverse operator*(const Reverse& x, double s) { return unary(x, x.a * s, s); }
inline Reverse operator*(double s, const Reverse& x) { return unary(x, s * x.a, s); }
inline Reverse operator/(const Reverse& x, double s) {
  const double inv = 1.0 / s;
  return unary(x, x.a * inv, inv);
}
inline Reverse operator/(double s, const Reverse& y) {
  const double inv = 1.0 / y.a, q = s * inv;
  return unary(y, q, -q * inv);
}

inline Reverse& Reverse::operator+=(const Reverse& o) { return *this = *this + o; }
inline Reverse& Reverse::operator-=(const Reverse& o) { return *this = *this - o; }
inline Reverse& Reverse::operator*=(const Reverse& o) { return *this = *this * o; }
inline Reverse& Reverse::operator/=(const Reverse& o) { return *this = *this / o; }
inline Reverse& Reverse::operator*=(double s) { return *this = *this * s; }

// Comparisons (of values) and the elementary functions: core/adjoint_functions.h.

}  // namespace vg
