// Reverse (core/reverse_scalar.h): one backward sweep of a sample recorded on the tape gives, for every
// parameter, what Sparse's forward partials give; values made outside samples are leaves; and a value used
// where it cannot be (outside any sample or leaf table, or a tape value after its sample) is a logic error.
#include "core/reverse_scalar.h"

#include <gtest/gtest.h>

#include <map>

#include "core/adjoint_functions.h"
#include "render/adjoint.h"

namespace vg {
namespace {

// Every elementary operation the path tracers use, on three inputs.
template <class T>
Vec3<T> sample_of(const T& x, const T& y, const T& z) {
  T f = sin(x * y) / sqrt(z * z + 1.0) + atan2(y, x) * exp(-x) + pow(y, 2.5) - hypot(x, z);
  f += abs(-y) * cos(z) - acos(x / (1.0 + abs(z))) + log(y) * tan(x) + pow(y, z) + 2.0 / (3.0 + y);
  T g = fmax(x, z) * erf(y) - asin(T(0.2) * x) + atan(z) * cbrt(y) + log1p(y) - expm1(x) + (1.0 - x) * y;
  g -= x;
  g *= 0.5;
  g /= y;
  return {f, g * f, T(0.25)};
}

std::map<uint32_t, double> as_map(const GradientPart& part) {
  std::map<uint32_t, double> out;
  for (const auto& [k, v] : part) out[k] = v;
  return out;
}

TEST(Reverse, OneSweepGivesWhatSparsePartialsGive) {
  Sparse::Partials pz;
  pz.push_back({0, 2.0});
  pz.push_back({2, -1.0});
  const Sparse xs(0.3, 0), ys(1.7, 1), zs(0.8, pz);
  const Color a(1.0, 0.5, 3.0);

  NonfiniteCounts nonfinite_sparse(3), nonfinite_reverse(3);
  GradientScratch& scratch = GradientScratch::local();
  scratch.clear();
  add_weighted_partials(sample_of(xs, ys, zs), a, scratch, nonfinite_sparse);
  const std::map<uint32_t, double> expected = as_map(scratch.take());

  ReverseLeaves leaves;
  ReverseTape tape;
  std::map<uint32_t, double> got;
  {
    const ReverseLeafScope building(leaves);
    const Reverse x(0.3, 0), y(1.7, 1), z = Reverse::from_sparse(zs);
    EXPECT_EQ(leaves.size(), 3u);
    const ReverseTapeScope recording(tape);
    tape.begin_pixel();
    const Vec3<Reverse> c = sample_of(x, y, z);
    EXPECT_GT(tape.nodes.size(), 20u);
    EXPECT_EQ(leaves.size(), 3u);  // inside a sample nothing becomes a leaf
    EXPECT_DOUBLE_EQ(c.x.a, sample_of(xs, ys, zs).x.a);
    add_weighted_reverse(c, a, tape, leaves, scratch, nonfinite_reverse);
    got = as_map(scratch.take());
  }
  ASSERT_EQ(got.size(), 3u);
  ASSERT_EQ(expected.size(), 3u);
  for (const auto& [k, v] : expected) {
    EXPECT_NEAR(got[k], v, 1e-12 * std::abs(v)) << "parameter " << k;
    EXPECT_GT(std::abs(v), 1e-3) << "parameter " << k;  // each parameter's term is there to be checked
  }
  EXPECT_EQ(nonfinite_reverse.counts(), std::vector<uint64_t>(3, 0));
}

TEST(Reverse, ValuesMadeOutsideSamplesAreLeavesAndConstantsStayConstant) {
  ReverseLeaves leaves;
  const ReverseLeafScope building(leaves);
  const Reverse x(2.0, 0), c(5.0);
  const Reverse y = x * x + c;  // a leaf: 2 x' = 4 along θ_0
  ASSERT_TRUE(y.is_leaf());
  ASSERT_EQ(leaves[y.leaf()].size(), 1u);
  EXPECT_EQ(leaves[y.leaf()][0].index, 0u);
  EXPECT_DOUBLE_EQ(leaves[y.leaf()][0].d, 4.0);
  EXPECT_TRUE((c * c + 1.0).constant());
  EXPECT_TRUE((x * 0.0).constant());  // a zero slope carries nothing
  EXPECT_EQ((x + 3.0).id, x.id);      // x + c has x's tangent
  EXPECT_FALSE(has_derivative(detach(y)));
}

TEST(Reverse, ANonFiniteParameterIsDroppedForThatSampleOnly) {
  ReverseLeaves leaves;
  ReverseTape tape;
  const ReverseLeafScope building(leaves);
  const Reverse x(0.0, 0), y(1.0, 1);
  const ReverseTapeScope recording(tape);
  tape.begin_pixel();
  const Reverse f = sqrt(x) + y * 2.0;  // ∂/∂θ_0 = 1 / (2 √0) = ∞; ∂/∂θ_1 = 2
  NonfiniteCounts nonfinite(2);
  GradientScratch& scratch = GradientScratch::local();
  scratch.clear();
  add_weighted_reverse(Vec3<Reverse>(f, f, f), Color(1.0, 0.0, 0.0), tape, leaves, scratch, nonfinite);
  const std::map<uint32_t, double> got = as_map(scratch.take());
  EXPECT_EQ(nonfinite.counts(), (std::vector<uint64_t>{1, 0}));
  ASSERT_EQ(got.count(0), 0u);
  EXPECT_DOUBLE_EQ(got.at(1), 2.0);
}

TEST(Reverse, UsesWhereNoTapeOrTableCanHoldThemAreLogicErrors) {
  ReverseLeaves leaves;
  ReverseTape tape;
  Reverse x, on_tape;
  {
    const ReverseLeafScope building(leaves);
    x = Reverse(1.0, 0);
    const ReverseTapeScope recording(tape);
    tape.begin_pixel();
    on_tape = x * x;
  }
  EXPECT_THROW(Reverse(1.0, 3), std::logic_error);  // θ seeded with no table being built
  EXPECT_THROW(x * x, std::logic_error);            // arithmetic outside samples and tables
  const ReverseLeafScope building(leaves);
  EXPECT_THROW(on_tape * x, std::logic_error);  // a tape value after its sample
}

}  // namespace
}  // namespace vg
