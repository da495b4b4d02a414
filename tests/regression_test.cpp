// The regression suite: every estimator's MAE_rel on small committed fd references (tests/data/regression/,
// written by scripts/make-regression-refs from experiments/regression.json) must stay within a margin of the
// value recorded with them, and naive must keep failing where the gradient is all boundary term.
#include <gtest/gtest.h>

#include <map>

#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

namespace {

const std::string kData = std::string(VISGRAD_SOURCE_DIR) + "/tests/data/regression/";

struct Case {
  std::string scene, param, estimator, cell;
  int spp = 0;
  double recorded = 0;  ///< MAE_rel when the data was written
};

// The harness's table.csv (header names the columns); the reference of a row is its cell's EXR.
std::vector<Case> read_cases() {
  const auto rows = test::read_csv(kData + "table.csv");
  std::vector<Case> cases;
  if (rows.empty()) return cases;
  std::map<std::string, size_t> column;
  for (size_t i = 0; i < rows[0].size(); ++i) column[rows[0][i]] = i;
  for (size_t r = 1; r < rows.size(); ++r) {
    const auto& f = rows[r];
    Case c;
    c.scene = f.at(column.at("scene"));
    c.param = f.at(column.at("param"));
    c.spp = std::stoi(f.at(column.at("spp")));
    c.estimator = f.at(column.at("estimator"));
    c.recorded = std::stod(f.at(column.at("mae_rel")));
    c.cell = c.scene + "__" + c.param + "__spp" + std::to_string(c.spp);
    cases.push_back(c);
  }
  return cases;
}

// A real change of noise (another sampling order) moves MAE_rel at 64 spp by about 10 %; a regression that
// matters (a lost boundary term, a biased weight) moves it by far more.
double allowed(double recorded) { return 1.25 * recorded + 0.003; }

// Scenes whose gradient is (nearly) all boundary term: naive must score close to an all-zero gradient.
bool boundary_dominated(const std::string& scene) {
  return scene == "fig3_sharp" || scene == "fig3_shadow" || scene == "shadow";
}

}  // namespace

TEST(Regression, EstimatorsStayWithinTheirRecordedError) {
  const std::vector<Case> cases = read_cases();
  ASSERT_GE(cases.size(), 24u) << "no regression data in " << kData << " (scripts/make-regression-refs)";
  for (const Case& c : cases) {
    SCOPED_TRACE(c.cell + " " + c.estimator);
    const Image ref = read_exr(kData + c.cell + ".exr");
    Scene scene = test::small_scene(c.scene + ".json", ref.width());
    const Parameter p = find_parameter(scene, c.param);
    const double now = mae_rel(test::estimate(scene, c.estimator, &p, c.spp, 0).gradient(), ref);
    std::printf("[ measured ] %-16s %-20s %-8s MAE_rel %.4f (recorded %.4f)\n", c.scene.c_str(),
                c.param.c_str(), c.estimator.c_str(), now, c.recorded);
    EXPECT_LE(now, allowed(c.recorded));
    if (c.estimator == "naive" && boundary_dominated(c.scene)) {
      const double zero = mae_rel(Image(ref.width(), ref.height()), ref);
      EXPECT_GT(now, 0.8 * zero) << "naive no longer misses the boundary term (all-zero gradient: " << zero
                                 << ")";
    }
  }
}

// The margin is not so loose that losing the boundary term would pass: on the boundary-dominated scenes
// the boundary methods' recorded errors, with margin, stay below what naive scores.
TEST(Regression, MarginSeparatesBoundaryMethodsFromNaive) {
  std::map<std::string, std::map<std::string, double>> recorded;
  for (const Case& c : read_cases()) recorded[c.scene][c.estimator] = c.recorded;
  ASSERT_FALSE(recorded.empty());
  for (const char* scene : {"fig3_sharp", "fig3_shadow", "shadow"}) {
    SCOPED_TRACE(scene);
    // A missing row is a failure, not a recorded error of 0 (what map::operator[] would read).
    ASSERT_TRUE(recorded.count(scene));
    const std::map<std::string, double>& row = recorded.at(scene);
    ASSERT_TRUE(row.count("naive"));
    for (const char* estimator : {"edge", "reparam", "hybrid"}) {
      ASSERT_TRUE(row.count(estimator)) << estimator << " has no recorded error";
      EXPECT_LT(allowed(row.at(estimator)), row.at("naive")) << estimator;
    }
  }
}

}  // namespace vg
