// The pair that proves the framework measures what it claims (issue: foundation): on shadow.json naive agrees
// with fd for parameters that move no discontinuity, and clearly disagrees for the occluder's translation,
// whose gradient is all boundary term (the occluder is above the frame: only its shadow is seen).
#include <gtest/gtest.h>

#include "estimators/reference_cache.h"
#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

// 32×32 fd references, rendered here (no cache): 16384 spp at eps 0.03 for the shadow, whose fd noise grows
// like 1/h; the continuous parameters are linear in θ, so any eps is exact and 4096 spp suffice.

TEST(NaiveVsFd, AgreeForContinuousParameters) {
  Scene scene = test::small_scene("shadow.json", 32);
  for (const char* name : {"floor_white.albedo", "light.radiance"}) {
    SCOPED_TRACE(name);
    const Parameter p = find_parameter(scene, name);
    Image ref = test::fd_reference_image(scene, p, 4096, 0.01);
    Estimate naive = test::estimate(scene, "naive", &p, 256, 1);
    const double err = mae_rel(naive.gradient(), ref);
    std::printf("[ measured ] shadow.json %s: naive MAE_rel %.4f (256 spp vs fd 4096 spp)\n", name, err);
    EXPECT_LT(err, 0.05);
  }
}

TEST(NaiveVsFd, NaiveMissesTheBoundaryTermOfTheShadow) {
  Scene scene = test::small_scene("shadow.json", 32);
  const Parameter p = find_parameter(scene, "occluder.translate.x");
  Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
  Estimate naive = test::estimate(scene, "naive", &p, 256, 1);
  Estimate fd = test::estimate(scene, "fd", &p, 1024, 1, 0, 0.03);
  const double naive_err = mae_rel(naive.gradient(), ref), fd_err = mae_rel(fd.gradient(), ref);
  std::printf("[ measured ] shadow.json occluder.translate.x: naive MAE_rel %.4f, fd(1024 spp) %.4f\n",
              naive_err, fd_err);
  EXPECT_GT(naive_err, 0.3);  // the missing boundary term
  EXPECT_LT(fd_err, 0.1);     // an independent fd run agrees with the reference: the reference is not noise
}

// A rough metal floor and the highlight of a smooth area light in its mirror direction, seen from 45°:
// nothing occludes the lobe. (Where something does, as the sphere in fig3_glossy's floor, naive is biased for
// the roughness with either distribution: the sampled directions move with α and the occluder's outline,
// fixed in directions, moves across the random numbers; measured 0.066 MAE_rel for GGX at 1024 spp, where
// fd's is 0.025.)
std::string highlight_scene(const std::string& distribution) {
  return R"({
    "camera": {"look_at": {"origin": [0, -2, 2], "target": [0, 0, 0], "up": [0, 0, 1]}, "fov": 40, "size": [32, 32]},
    "render": {"max_depth": 2},
    "materials": {"metal": {"type": "roughconductor", "roughness": 0.15, "specular": 0.9, "distribution": ")" +
         distribution + R"("}},
    "objects": {
      "floor": {"shape": {"generator": "rectangle"}, "transform": {"scale": 3}, "material": "metal"},
      "light": {"shape": {"generator": "rectangle"},
                "transform": {"translate": [0, 2, 2], "rotate": [135, 0, 0], "scale": 0.4},
                "emitter": {"type": "smooth_area", "radiance": 10, "band": 0.2}}}})";
}

TEST(NaiveVsFd, AgreeForBeckmannRoughness) {
  // naive is the Jet through Beckmann's D, its Λ with erf and its sampled normals; fd at α = 0.15 ± 0.005.
  const Scene scene = load_scene_from_text(highlight_scene("beckmann"), "highlight_beckmann.json");
  const Scene ggx = load_scene_from_text(highlight_scene("ggx"), "highlight_ggx.json");
  const Parameter p = find_parameter(scene, "metal.roughness");
  Image ref = test::fd_reference_image(scene, p, 4096, 0.005);
  Estimate naive = test::estimate(scene, "naive", &p, 256, 1);
  const double err = mae_rel(naive.gradient(), ref);
  // The key reaches the renderer: in GGX the same scene has another image and another gradient.
  Estimate naive_ggx = test::estimate(ggx, "naive", &p, 256, 1);
  const double gradient_gap = mae_rel(naive_ggx.gradient(), ref);
  const double primal_gap = mae_rel(naive_ggx.primal, naive.primal);
  std::printf(
      "[ measured ] Beckmann highlight, metal.roughness: naive MAE_rel %.4f (256 spp vs fd 4096 spp); GGX's "
      "gradient %.3f and primal %.3f from Beckmann's\n",
      err, gradient_gap, primal_gap);
  EXPECT_EQ(naive.nonfinite_total(), 0u);
  EXPECT_LT(err, 0.03);
  EXPECT_GT(gradient_gap, 5 * err);
  EXPECT_GT(primal_gap, 0.03);  // the cores agree at α = 0.15; the tails differ
}

}  // namespace vg
