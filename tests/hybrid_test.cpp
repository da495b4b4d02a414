// The hybrid estimator counts every boundary term once: where the only discontinuities are primary it agrees
// with edge sampling, where they are all secondary (a shadow, the occluder out of frame) with reparam —
// "agrees" meaning the difference of the two means is at the level of their noise, which the wrong pairing
// (naive, missing the boundary term) is shown to fail.
#include <gtest/gtest.h>

#include <cmath>

#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

namespace {

struct Moments {
  std::vector<double> mean, var;  // per value; var of one run
};

Moments runs_of(const Scene& scene, const std::string& estimator, const Parameter& p, int spp, int runs,
                uint64_t first_seed) {
  Moments m;
  for (int k = 0; k < runs; ++k) {
    const Image g = test::estimate(scene, estimator, &p, spp, first_seed + k).gradient();
    if (m.mean.empty()) m.mean.assign(g.values().size(), 0), m.var.assign(g.values().size(), 0);
    for (size_t i = 0; i < g.values().size(); ++i) {
      m.mean[i] += g.values()[i] / runs;
      m.var[i] += g.values()[i] * g.values()[i] / runs;
    }
  }
  for (size_t i = 0; i < m.mean.size(); ++i)
    m.var[i] = std::max(0.0, (m.var[i] - m.mean[i] * m.mean[i]) * runs / (runs - 1));
  return m;
}

// Mean over values of z² = (mean_a − mean_b)² / (var_a/runs + var_b/runs): about 1 when both estimate the
// same expectation, large when they differ by more than their noise.
double mean_z2(const Moments& a, const Moments& b, int runs) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < a.mean.size(); ++i) {
    const double se2 = (a.var[i] + b.var[i]) / runs;
    if (!(se2 > 1e-20)) continue;
    sum += std::pow(a.mean[i] - b.mean[i], 2) / se2;
    ++n;
  }
  return sum / double(n);
}

constexpr int kRuns = 8;

}  // namespace

TEST(Hybrid, EqualsEdgeWhereTheDiscontinuitiesArePrimary) {
  // fig3_sharp's cube and light without the floor, and no sky: a convex object casts nothing on itself, so
  // the only discontinuities are its silhouettes and creases seen from the camera. (Under a sky, the light's
  // outline against it is a secondary discontinuity seen from the cube: then hybrid and edge differ.)
  Scene scene = load_scene_from_text(R"({
    "camera": {"look_at": {"origin": [0, -4.0, 2.2], "target": [0, 0, 0.5]}, "fov": 32, "size": [24, 24]},
    "render": {"max_depth": 2},
    "materials": {"red": {"type": "diffuse", "albedo": [0.7, 0.25, 0.2]}},
    "objects": {
      "object": {"shape": {"generator": "cube"}, "material": "red",
                 "transform": {"translate": [0, 0, 0.75], "rotate": [25, 15, 35], "scale": 0.45}},
      "light": {"shape": {"generator": "rectangle"}, "emitter": {"type": "smooth_area", "radiance": 14},
                "transform": {"translate": [0.6, -0.8, 3.5], "rotate": [180, 0, 0], "scale": 0.7}}}})",
                                     "primary_only.json");
  const Parameter p = find_parameter(scene, "object.translate.x");
  // Precise enough to see a bias of 0.4 % of max |g|: the control variates' weights once had one here,
  // where the shading point moves relative to the light (mean z² 13.7 at 32 runs × 64 spp, 4.0 at this size).
  const int runs = 2 * kRuns;
  const Moments hybrid = runs_of(scene, "hybrid", p, 32, runs, 0);
  const Moments edge = runs_of(scene, "edge", p, 32, runs, 100);
  const Moments naive = runs_of(scene, "naive", p, 32, runs, 200);
  const double same = mean_z2(hybrid, edge, runs), wrong = mean_z2(naive, edge, runs);
  std::printf("[ measured ] primary-only cube: mean z² hybrid vs edge %.2f, naive vs edge %.2f\n", same,
              wrong);
  EXPECT_LT(same, 2.0);
  EXPECT_GT(wrong, 4.0);
}

TEST(Hybrid, EqualsReparamOnAShadowSeenWithoutItsOccluder) {
  Scene scene = test::small_scene("shadow.json", 24);
  const Parameter p = find_parameter(scene, "occluder.translate.x");
  const Moments hybrid = runs_of(scene, "hybrid", p, 16, kRuns, 0);
  const Moments reparam = runs_of(scene, "reparam", p, 16, kRuns, 100);
  const Moments naive = runs_of(scene, "naive", p, 16, kRuns, 200);
  const double same = mean_z2(hybrid, reparam, kRuns), wrong = mean_z2(naive, reparam, kRuns);
  std::printf("[ measured ] shadow.json: mean z² hybrid vs reparam %.2f, naive vs reparam %.2f\n", same,
              wrong);
  EXPECT_LT(same, 2.0);
  EXPECT_GT(wrong, 4.0);
}

// Against fd, where both kinds of discontinuity are present (the cube and its shadow).
TEST(Hybrid, MatchesFdOnPrimaryAndSecondaryDiscontinuities) {
  for (const char* name : {"fig3_sharp.json", "fig3_shadow.json"}) {
    Scene scene = test::small_scene(name, 32);
    const Parameter p = find_parameter(scene, "object.translate.x");
    const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
    const double hybrid = mae_rel(test::estimate(scene, "hybrid", &p, 64, 1).gradient(), ref);
    const double zero = mae_rel(Image(ref.width(), ref.height()), ref);
    std::printf("[ measured ] %s at 64 spp: hybrid MAE_rel %.4f (all-zero gradient %.4f)\n", name, hybrid,
                zero);
    EXPECT_LT(hybrid, 0.05);
    EXPECT_LT(hybrid, 0.5 * zero);
  }
}

// Hybrid's extra noise over naive on a glossy reflection of a diffuse sphere. With the camera ray left alone
// its hit slides over the sphere as it moves; the convolution of the diffuse integral there once followed the
// sliding frame (κ-amplified ∂k), and the pair traced two different camera rays, so the control variate could
// not cancel it. Mean per-pixel std, this test's 8 runs: 1.73× naive's now; 3.34× with the outer direction
// moving with the frame, 2.39× with the pair's camera rays drawn apart.
TEST(Hybrid, OnAGlossyReflectionIsNotMuchNoisierThanNaive) {
  Scene scene = test::small_scene("fig3_glossy.json", 24);
  const Parameter p = find_parameter(scene, "object.translate.x");
  auto mean_std = [](const Moments& m) {
    double sum = 0;
    for (double v : m.var) sum += std::sqrt(v);
    return sum / double(m.var.size());
  };
  const double hybrid = mean_std(runs_of(scene, "hybrid", p, 16, kRuns, 0));
  const double naive = mean_std(runs_of(scene, "naive", p, 16, kRuns, 100));
  std::printf("[ measured ] fig3_glossy: hybrid's noise %.3g, naive's %.3g, ratio %.2f\n", hybrid, naive,
              hybrid / naive);
  EXPECT_LT(hybrid / naive, 2.0);
}

TEST(Hybrid, BitwiseIdenticalForOneAndTwoThreads) {
  Scene scene = test::small_scene("fig3_shadow.json", 12);
  const Parameter p = find_parameter(scene, "object.translate.x");
  const Image one = test::estimate(scene, "hybrid", &p, 2, 5, 1).gradient();
  const Image two = test::estimate(scene, "hybrid", &p, 2, 5, 2).gradient();
  EXPECT_EQ(one.values(), two.values());
}

}  // namespace vg
