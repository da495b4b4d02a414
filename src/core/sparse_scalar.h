#pragma once
// Sparse: a forward-mode dual number whose derivative is a short list of (parameter index, ∂/∂θ_index) —
// the scalar of the adjoint pass (docs/design.md § Adjoint gradients). A path meets few of a request's
// parameters (the texels it looks up, the controls under the vertices it hits, its objects' poses), so one
// pass carries every parameter of a request at a cost that grows with what a sample touches, not with K.
// Each operation applies the same chain rule as ceres::Jet, component by component, so a sample's
// derivative along θ_k is the one a Jet pass carrying θ_k computes (up to rounding): the adjoint inherits the
// forward estimators' validation.
#include <cmath>
#include <cstdint>
#include <new>
#include <utility>

namespace vg {

struct Partial {
  uint32_t index;  ///< the parameter's position in the request
  double d;        ///< ∂ value / ∂θ_index
};

/// Blocks of partials for PartialList: capacities 2, 4, 8, …, 2¹⁵ partials, each class a per-thread free
/// list, so that the values of a pass, made and dropped by the million, do not go through malloc. A block
/// freed on another thread than its own joins that thread's list; each list keeps at most kKeep blocks and
/// 8 MiB. Once a thread's lists are destroyed (at its exit, values in other thread-locals may be freed after
/// them), blocks go back to the heap directly.
class PartialBlocks {
 public:
  static constexpr int kClasses = 15;
  static constexpr int kKeep = 4096;
  static constexpr size_t kKeepBytes = size_t(8) << 20;
  /// The smallest class capacity ≥ n (n ≥ 2).
  static uint32_t capacity_for(size_t n) {
    uint32_t c = 2;
    while (c < n) c *= 2;
    return c;
  }
  static Partial* take(uint32_t capacity) {
    const int k = class_of(capacity);
    if (k < kClasses && !gone()) {
      List& list = lists()[k];
      if (list.size > 0) return list.blocks[--list.size];
    }
    return static_cast<Partial*>(::operator new(capacity * sizeof(Partial)));
  }
  static void give(Partial* block, uint32_t capacity) {
    const int k = class_of(capacity);
    if (k < kClasses && !gone()) {
      List& list = lists()[k];
      if (list.size < kKeep && size_t(list.size + 1) * capacity * sizeof(Partial) <= kKeepBytes) {
        list.blocks[list.size++] = block;
        return;
      }
    }
    ::operator delete(block);
  }

 private:
  struct List {
    Partial* blocks[kKeep];
    int size = 0;
    ~List() {
      gone() = true;
      for (int i = 0; i < size; ++i) ::operator delete(blocks[i]);
      size = 0;
    }
  };
  static int class_of(uint32_t capacity) {  // capacity a power of two ≥ 2
    int k = 0;
    while ((2u << k) < capacity) ++k;
    return k;
  }
  // Whether this thread's lists are destroyed (a trivially destructible thread-local: valid to the end).
  static bool& gone() {
    thread_local bool destroyed = false;
    return destroyed;
  }
  static List* lists() {
    thread_local List per_thread[kClasses];
    return per_thread;
  }
};

/// A short list of partials: one in place (a seed, or a value that depends on one parameter: every value of a
/// one-parameter pass), more on the heap. 24 bytes, so that a Sparse is 32 (a scene state in Sparse is twice
/// a Jet<1> one); copies move only the partials in use, and a value without partials is never allocated.
class PartialList {
 public:
  PartialList() = default;
  PartialList(const PartialList& o) { copy_from(o); }
  PartialList(PartialList&& o) noexcept { take_from(o); }
  PartialList& operator=(const PartialList& o) {
    if (this != &o) {
      size_ = 0;
      copy_from(o);
    }
    return *this;
  }
  PartialList& operator=(PartialList&& o) noexcept {
    if (this != &o) {
      release();
      take_from(o);
    }
    return *this;
  }
  ~PartialList() { release(); }

  bool empty() const { return size_ == 0; }
  size_t size() const { return size_; }
  const Partial* data() const { return on_heap() ? heap_ : &one_; }
  Partial* data() { return on_heap() ? heap_ : &one_; }
  const Partial* begin() const { return data(); }
  const Partial* end() const { return data() + size_; }
  Partial* begin() { return data(); }
  Partial* end() { return data() + size_; }
  const Partial& operator[](size_t i) const { return data()[i]; }
  Partial& operator[](size_t i) { return data()[i]; }
  /// Room for n partials (the contents kept).
  void reserve(size_t n) {
    if (n <= capacity_) return;
    const uint32_t capacity = PartialBlocks::capacity_for(n);
    Partial* grown = PartialBlocks::take(capacity);
    const Partial* from = data();
    for (uint32_t i = 0; i < size_; ++i) grown[i] = from[i];
    if (on_heap()) PartialBlocks::give(heap_, capacity_);
    heap_ = grown, capacity_ = capacity;
  }
  void push_back(const Partial& p) {
    if (size_ == capacity_) reserve(size_t(capacity_) + 1);
    data()[size_++] = p;
  }

 private:
  bool on_heap() const { return capacity_ > 1; }
  void copy_from(const PartialList& o) {  // *this holds no partials
    reserve(o.size_);
    Partial* to = data();
    const Partial* from = o.data();
    for (uint32_t i = 0; i < o.size_; ++i) to[i] = from[i];
    size_ = o.size_;
  }
  void take_from(PartialList& o) {  // *this holds nothing, not even a heap block
    size_ = o.size_, capacity_ = o.capacity_;
    if (o.on_heap())
      heap_ = o.heap_, o.capacity_ = 1;
    else
      one_ = o.one_;
    o.size_ = 0;
  }
  void release() {
    if (on_heap()) PartialBlocks::give(heap_, capacity_);
    capacity_ = 1, size_ = 0;
  }

  uint32_t size_ = 0, capacity_ = 1;  ///< capacity 1: the partial in place
  union {
    Partial one_;
    Partial* heap_;
  };
};

class Sparse {
 public:
  using Partials = PartialList;

  double a = 0;  ///< the value (named as Jet's)
  Partials v;    ///< partials in increasing index (one may be zero: a cancellation keeps its entry)

  Sparse() = default;
  explicit Sparse(double value) : a(value) {}
  /// θ itself in slot k.
  Sparse(double value, int k) : a(value) { v.push_back({uint32_t(k), 1.0}); }
  Sparse(double value, Partials partials) : a(value), v(std::move(partials)) {}

  Sparse& operator+=(const Sparse& o);
  Sparse& operator-=(const Sparse& o);
  Sparse& operator*=(const Sparse& o) { return *this = *this * o; }
  Sparse& operator/=(const Sparse& o) { return *this = *this / o; }
  Sparse& operator+=(double s) {
    a += s;
    return *this;
  }
  Sparse& operator-=(double s) {
    a -= s;
    return *this;
  }
  Sparse& operator*=(double s);
  Sparse& operator/=(double s) { return *this *= 1.0 / s; }

  friend Sparse operator*(const Sparse& x, const Sparse& y);
  friend Sparse operator/(const Sparse& x, const Sparse& y);
};

/// α x + β y, partial by partial (indices merged in order).
inline Sparse::Partials combine(double alpha, const Sparse::Partials& x, double beta,
                                const Sparse::Partials& y) {
  Sparse::Partials out;
  // The common case of a one-parameter pass: one partial each, of the same parameter.
  if (x.size() == 1 && y.size() == 1 && x[0].index == y[0].index) {
    out.push_back({x[0].index, alpha * x[0].d + beta * y[0].d});
    return out;
  }
  if (x.empty()) {
    out.reserve(y.size());
    for (const Partial& p : y) out.push_back({p.index, beta * p.d});
    return out;
  }
  if (y.empty()) {
    out.reserve(x.size());
    for (const Partial& p : x) out.push_back({p.index, alpha * p.d});
    return out;
  }
  if (x.size() + y.size() > 2) out.reserve(x.size() + y.size());
  size_t i = 0, j = 0;
  while (i < x.size() && j < y.size()) {
    if (x[i].index < y[j].index) {
      out.push_back({x[i].index, alpha * x[i].d}), ++i;
    } else if (y[j].index < x[i].index) {
      out.push_back({y[j].index, beta * y[j].d}), ++j;
    } else {
      out.push_back({x[i].index, alpha * x[i].d + beta * y[j].d}), ++i, ++j;
    }
  }
  for (; i < x.size(); ++i) out.push_back({x[i].index, alpha * x[i].d});
  for (; j < y.size(); ++j) out.push_back({y[j].index, beta * y[j].d});
  return out;
}

/// The partials of x + y (no scaling: the sums Jet makes).
inline Sparse::Partials add_partials(const Sparse::Partials& x, const Sparse::Partials& y, double sign) {
  if (y.empty()) return x;
  if (x.empty() && sign == 1.0) return y;
  Sparse::Partials out;
  if (x.size() == 1 && y.size() == 1 && x[0].index == y[0].index) {  // as in combine
    out.push_back({x[0].index, sign > 0 ? x[0].d + y[0].d : x[0].d - y[0].d});
    return out;
  }
  if (x.size() + y.size() > 2) out.reserve(x.size() + y.size());
  size_t i = 0, j = 0;
  while (i < x.size() && j < y.size()) {
    if (x[i].index < y[j].index)
      out.push_back(x[i++]);
    else if (y[j].index < x[i].index)
      out.push_back({y[j].index, sign * y[j].d}), ++j;
    else
      out.push_back({x[i].index, sign > 0 ? x[i].d + y[j].d : x[i].d - y[j].d}), ++i, ++j;
  }
  for (; i < x.size(); ++i) out.push_back(x[i]);
  for (; j < y.size(); ++j) out.push_back({y[j].index, sign * y[j].d});
  return out;
}

inline Sparse scaled(const Sparse& x, double value, double slope) {
  if (x.v.empty()) return Sparse(value);
  Sparse out(value);
  out.v.reserve(x.v.size());
  for (const Partial& p : x.v) out.v.push_back({p.index, slope * p.d});
  return out;
}

inline Sparse& Sparse::operator+=(const Sparse& o) {
  a += o.a;
  if (!o.v.empty()) v = add_partials(v, o.v, 1.0);
  return *this;
}
inline Sparse& Sparse::operator-=(const Sparse& o) {
  a -= o.a;
  if (!o.v.empty()) v = add_partials(v, o.v, -1.0);
  return *this;
}
inline Sparse& Sparse::operator*=(double s) {
  a *= s;
  for (Partial& p : v) p.d *= s;
  return *this;
}

inline Sparse operator+(const Sparse& x) { return x; }
inline Sparse operator-(const Sparse& x) { return scaled(x, -x.a, -1.0); }
inline Sparse operator+(const Sparse& x, const Sparse& y) {
  return Sparse(x.a + y.a, add_partials(x.v, y.v, 1.0));
}
inline Sparse operator-(const Sparse& x, const Sparse& y) {
  return Sparse(x.a - y.a, add_partials(x.v, y.v, -1.0));
}
inline Sparse operator+(const Sparse& x, double s) { return Sparse(x.a + s, x.v); }
inline Sparse operator+(double s, const Sparse& x) { return Sparse(s + x.a, x.v); }
inline Sparse operator-(const Sparse& x, double s) { return Sparse(x.a - s, x.v); }
inline Sparse operator-(double s, const Sparse& x) { return scaled(x, s - x.a, -1.0); }
inline Sparse operator*(const Sparse& x, double s) { return scaled(x, x.a * s, s); }
inline Sparse operator*(double s, const Sparse& x) { return scaled(x, s * x.a, s); }
inline Sparse operator*(const Sparse& x, const Sparse& y) {
  if (y.v.empty()) return scaled(x, x.a * y.a, y.a);
  if (x.v.empty()) return scaled(y, x.a * y.a, x.a);
  return Sparse(x.a * y.a, combine(y.a, x.v, x.a, y.v));
}
// A temporary on the left (or right) is updated in place, its partials' block reused: the same arithmetic as
// the overloads above (IEEE sums and products are commutative), one allocation fewer per operation.
inline Sparse operator-(Sparse&& x) {
  x.a = -x.a;
  for (Partial& p : x.v) p.d = -p.d;
  return std::move(x);
}
inline Sparse operator+(Sparse&& x, const Sparse& y) { return std::move(x += y); }
inline Sparse operator+(const Sparse& x, Sparse&& y) { return std::move(y += x); }
inline Sparse operator+(Sparse&& x, Sparse&& y) { return std::move(x += y); }
inline Sparse operator-(Sparse&& x, const Sparse& y) { return std::move(x -= y); }
inline Sparse operator+(Sparse&& x, double s) { return std::move(x += s); }
inline Sparse operator+(double s, Sparse&& x) { return std::move(x += s); }
inline Sparse operator-(Sparse&& x, double s) { return std::move(x -= s); }
inline Sparse operator-(double s, Sparse&& x) {
  x.a = s - x.a;
  for (Partial& p : x.v) p.d = -p.d;
  return std::move(x);
}
inline Sparse operator*(Sparse&& x, double s) { return std::move(x *= s); }
inline Sparse operator*(double s, Sparse&& x) { return std::move(x *= s); }
inline Sparse operator*(Sparse&& x, const Sparse& y) {
  if (y.v.empty()) return std::move(x *= y.a);
  return static_cast<const Sparse&>(x) * y;
}
inline Sparse operator*(const Sparse& x, Sparse&& y) {
  if (x.v.empty()) return std::move(y *= x.a);
  return x * static_cast<const Sparse&>(y);
}
inline Sparse operator*(Sparse&& x, Sparse&& y) { return std::move(x) * static_cast<const Sparse&>(y); }
inline Sparse operator/(Sparse&& x, double s) { return std::move(x *= 1.0 / s); }

// As Jet: (x/y)' = (x' − (x/y) y') / y.
inline Sparse operator/(const Sparse& x, const Sparse& y) {
  const double inv = 1.0 / y.a, q = x.a * inv;
  if (y.v.empty()) return scaled(x, q, inv);
  return Sparse(q, combine(inv, x.v, -q * inv, y.v));
}
inline Sparse operator/(const Sparse& x, double s) {
  const double inv = 1.0 / s;
  return scaled(x, x.a * inv, inv);
}
inline Sparse operator/(double s, const Sparse& y) {
  const double inv = 1.0 / y.a, q = s * inv;
  return scaled(y, q, -q * inv);
}

// Comparisons (of values) and the elementary functions: core/adjoint_functions.h.

}  // namespace vg
