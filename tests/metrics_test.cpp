#include <gtest/gtest.h>

#include "metrics/error_metrics.h"

namespace vg {

namespace {
Image image_of(std::vector<double> values) {
  Image img(int(values.size() / 3), 1);
  img.values() = values;
  return img;
}
}  // namespace

TEST(Metrics, MaeRelFollowsTheDefinition) {
  // max |ref| = 2, threshold 0.02: only the values 1 and -2 count (0.01 and 0 are masked out).
  Image ref = image_of({0, 1, -2, 0.01, 0, 0});
  Image g = image_of({5, 1.5, -2, 0, 7, 0});
  EXPECT_DOUBLE_EQ(mae_rel(g, ref), (0.5 + 0.0) / 2 / 2);
  EXPECT_DOUBLE_EQ(mae_rel(ref, ref), 0.0);
  EXPECT_NEAR(rmse(g, ref), std::sqrt((25 + 0.25 + 0 + 1e-4 + 49) / 6), 1e-12);
  // The worst value counts wherever it is, masked or not: |7 − 0| / 2.
  EXPECT_DOUBLE_EQ(max_rel(g, ref), 3.5);
  // ⟨g, ref⟩ / ⟨ref, ref⟩ = (1.5 + 4) / (1 + 4 + 1e-4).
  EXPECT_DOUBLE_EQ(projection(g, ref), 5.5 / 5.0001);
  EXPECT_DOUBLE_EQ(projection(ref, ref), 1.0);
}

TEST(Metrics, ZeroEstimatorOnAFlatReferenceHasErrorOne) {
  Image ref = image_of({3, 3, 3, -3, -3, -3});
  Image zero = image_of({0, 0, 0, 0, 0, 0});
  EXPECT_DOUBLE_EQ(mae_rel(zero, ref), 1.0);
}

TEST(Metrics, RejectsMismatchedOrZeroReferences) {
  EXPECT_THROW(mae_rel(Image(2, 2), Image(3, 2)), std::invalid_argument);
  EXPECT_THROW(mae_rel(Image(2, 2), Image(2, 2)), std::invalid_argument);
}

TEST(Metrics, RunStatisticsSeparateBiasFromNoise) {
  Image ref = image_of({1, 1, 1});
  // Two runs symmetric about 1.2: the mean is off by 0.2 (bias), each run by 0.1 or 0.3.
  std::vector<Image> runs = {image_of({1.1, 1.1, 1.1}), image_of({1.3, 1.3, 1.3})};
  RunStatistics s = run_statistics(runs, ref);
  EXPECT_EQ(s.runs, 2);
  EXPECT_NEAR(s.mae_rel, 0.2, 1e-12);
  EXPECT_NEAR(s.bias_rel, 0.2, 1e-12);
  EXPECT_NEAR(s.std_rel, std::sqrt(0.02), 1e-12);        // sample std of {1.1, 1.3}
  EXPECT_NEAR(s.max_rel, 0.3, 1e-12);                    // the worse run's worst value
  EXPECT_LT(run_statistics({runs[0]}, ref).std_rel, 0);  // undefined with one run
}

}  // namespace vg
