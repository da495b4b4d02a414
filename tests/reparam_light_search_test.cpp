// The emitter integral's search rays (emitter_integral.h): light sample k follows the occluders the other
// samples hit, and in a small light's penumbra they often all miss the occluder; the search rays find it.
#include <gtest/gtest.h>

#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

// stab_small_uniform_light: a sphere light of radius 0.05 over a floor, a sphere translating between them.
// Measured at 32×32, 64 spp against fd at 16384 spp (the stability experiment's setting), 4 runs:
// the projection 0.676 without search rays, 0.933 with the default 4 (0.976 with 8); naive has no
// boundary term and projects about 0.
TEST(ReparamLightSearch, SmallSphereLightPenumbraIsRecovered) {
  const Scene scene = test::small_scene("stab_small_uniform_light.json", 32);
  const Parameter p = find_parameter(scene, "object.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 16384, 1e-3);
  auto mean_projection = [&](const char* estimator, int search_rays) {
    EstimatorOptions options;
    options.reparam.light_search_rays = search_rays;
    double sum = 0;
    for (uint64_t seed = 0; seed < 2; ++seed)
      sum += projection(test::estimate(scene, estimator, &p, 64, seed, options).gradient(), ref);
    return sum / 2;
  };
  const double with_search = mean_projection("reparam", 4), without = mean_projection("reparam", 0);
  const double hybrid = mean_projection("hybrid", 4), naive = mean_projection("naive", 4);
  std::printf(
      "[ measured ] small sphere light proj: reparam %.3f (without search rays %.3f), hybrid %.3f, "
      "naive %.3f\n",
      with_search, without, hybrid, naive);
  EXPECT_GT(with_search, 0.85);
  EXPECT_LT(with_search, 1.15);
  EXPECT_GT(hybrid, 0.85);
  EXPECT_LT(without, 0.8);
  EXPECT_LT(naive, 0.2);
}

}  // namespace vg
