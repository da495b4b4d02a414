// The adjoint request: for the same scene, seed and spp, every estimator's g_k = Σ_pixels A · ∂I/∂θ_k from
// one adjoint pass equals the contraction of its forward gradient image J_k with A, parameter by parameter,
// to rounding — for every kind of parameter. This is what makes the adjoint inherit the forward estimators'
// validation against fd. Also: bitwise the same for any thread count, and its errors.
#include "render/adjoint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimators/param_passes.h"
#include "optimize/heightfield_stages.h"
#include "test_util.h"

namespace vg {
namespace {

// A textured floor, a displaced glossy sphere and a smooth area light: pose, material, texel, displacement,
// light and camera parameters on one small scene.
Scene mixed_scene() {
  return load_scene_from_text(
      R"({"camera": {"look_at": {"origin": [0, -3.2, 2.4], "target": [0, 0.2, 0.4], "up": [0, 0, 1]},
                     "fov": 40, "size": [16, 16]},
          "render": {"max_depth": 3},
          "materials": {"floor_tex": {"type": "diffuse", "albedo": {"texture": {"resolution": [4, 4], "value": 0.6}}},
                        "gloss": {"type": "roughconductor", "roughness": 0.3},
                        "red": {"type": "diffuse", "albedo": [0.7, 0.3, 0.2]}},
          "objects": {"floor": {"shape": {"generator": "rectangle"}, "transform": {"scale": 1.6},
                                "material": "floor_tex"},
                      "ball": {"shape": {"generator": "sphere", "subdivisions": 3,
                                         "displace": {"controls": [4, 4], "scale": 0.1}},
                               "transform": {"translate": [0, 0.2, 0.7], "scale": 0.5}, "material": "red"},
                      "bump": {"shape": {"generator": "sphere", "subdivisions": 2},
                               "transform": {"translate": [0.8, -0.3, 0.3], "scale": 0.3}, "material": "gloss"},
                      "light": {"shape": {"generator": "rectangle"},
                                "transform": {"translate": [0.3, 0.2, 3], "rotate": [180, 0, 0], "scale": 0.8},
                                "emitter": {"type": "smooth_area", "radiance": 9, "band": 0.15}}}})",
      "adjoint_mixed.json");
}

// A deterministic adjoint image with values of both signs.
Image random_adjoint(const Scene& scene, uint32_t seed) {
  Image a(scene.camera.width, scene.camera.height);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double& v : a.values()) v = u(rng);
  return a;
}

Estimate adjoint_estimate(const Scene& scene, const std::string& estimator,
                          const std::vector<Parameter>& params, const Image& adjoint, int spp, uint64_t seed,
                          int threads = 0) {
  return test::estimate(scene, estimator, params, spp, seed, {}, threads, &adjoint);
}

// Adjoint against the forward images contracted with A, parameter by parameter: |difference| within 1e-9 of
// Σ |A| |J_k| (the scale rounding works at; a g_k near zero by cancellation is still checked to that).
void expect_adjoint_matches_forward(const Scene& scene, const std::string& estimator,
                                    const std::vector<Parameter>& params, int spp) {
  const Image a = random_adjoint(scene, 7);
  const Estimate forward = test::estimate(scene, estimator, params, spp, 3);
  const Estimate adjoint = adjoint_estimate(scene, estimator, params, a, spp, 3);
  ASSERT_EQ(adjoint.adjoint_gradient.size(), params.size());
  EXPECT_TRUE(adjoint.gradients.empty());
  int nonzero = 0;
  for (size_t k = 0; k < params.size(); ++k) {
    const Image& j = forward.gradients[k];
    double scale = 0;
    for (size_t i = 0; i < j.values().size(); ++i) scale += std::abs(a.values()[i] * j.values()[i]);
    const double expected = contract(a, j);
    EXPECT_NEAR(adjoint.adjoint_gradient[k], expected, 1e-9 * scale + 1e-300)
        << estimator << " " << params[k].name << " (scale " << scale << ")";
    nonzero += scale > 0;
  }
  // Every parameter here changes the image: a pass that dropped them all would agree with zeros.
  EXPECT_EQ(nonzero, int(params.size())) << estimator;
  // The primal is the θ₀ render either way (fd's: the mean of its first parameter's sides).
  EXPECT_EQ(adjoint.primal.values(), forward.primal.values()) << estimator;
}

const char* kMixedParams =
    "ball.translate.x,ball.rotate.z,ball.scale,bump.translate.z,floor_tex.albedo.1.2,floor_tex.albedo,"
    "gloss.roughness,red.albedo,ball.displace.1.1,ball.displace.2.2,light.radiance,light.translate.x,"
    "camera.translate.y";

}  // namespace

class AdjointOf : public testing::TestWithParam<const char*> {};

TEST_P(AdjointOf, MatchesItsForwardImagesForEveryParameterKind) {
  const Scene s = mixed_scene();
  expect_adjoint_matches_forward(s, GetParam(), find_parameters(s, kMixedParams), 2);
}

INSTANTIATE_TEST_SUITE_P(Adjoint, AdjointOf, testing::Values("naive", "reparam", "edge", "hybrid"));

TEST(Adjoint, FdMatchesItsForwardImagesForEveryParameterKind) {
  const Scene s = mixed_scene();
  expect_adjoint_matches_forward(
      s, "fd", find_parameters(s, "ball.translate.x,floor_tex.albedo.1.2,light.radiance"), 4);
}

TEST(Adjoint, HeightfieldControlsAndPointLights) {
  // Heightfield controls (the terrain of opt_heightfield with 3 × 3 controls), for every estimator.
  Scene terrain = flat_heightfield_scene(test::scene_path("opt_heightfield.json"), "terrain", 3);
  terrain.camera.width = terrain.camera.height = 12;
  const std::vector<Parameter> heights = find_parameters(terrain, "terrain.height.*");
  for (const char* e : {"naive", "reparam", "edge", "hybrid"})
    expect_adjoint_matches_forward(terrain, e, heights, 2);
  // A point light's position: naive (the boundary methods refuse point lights).
  Scene point = test::small_scene("stab_point_light.json", 12);
  std::vector<Parameter> lamp;
  for (const Parameter& p : list_parameters(point))
    if (p.kind == ParamKind::kEmitterTranslate) lamp.push_back(p);
  ASSERT_FALSE(lamp.empty());
  expect_adjoint_matches_forward(point, "naive", lamp, 4);
}

TEST(Adjoint, ManyParametersAcrossSeveralForwardPasses) {
  // 16 texels, the 9 displacement controls of rows and columns 0–2 (the camera sees them all) and the
  // translations: the forward request takes two passes, the adjoint one; parameter k's gradient does not
  // depend on what was carried beside it.
  const Scene s = mixed_scene();
  expect_adjoint_matches_forward(
      s, "naive", find_parameters(s, "floor_tex.albedo.*.*,ball.displace.[0-2].[0-2],ball.translate.?"), 2);
}

TEST(Adjoint, BitwiseTheSameForAnyThreadCount) {
  const Scene s = mixed_scene();
  const std::vector<Parameter> params = find_parameters(s, kMixedParams);
  const Image a = random_adjoint(s, 11);
  for (const char* e : {"naive", "edge"}) {
    const Estimate one = adjoint_estimate(s, e, params, a, 2, 5, 1);
    const Estimate two = adjoint_estimate(s, e, params, a, 2, 5, 2);
    EXPECT_EQ(one.adjoint_gradient, two.adjoint_gradient) << e;
  }
}

TEST(Adjoint, RefusesAnAdjointOfTheWrongSizeOrWithNonFiniteValues) {
  const Scene s = mixed_scene();
  const std::vector<Parameter> params = find_parameters(s, "ball.translate.x");
  auto error = [&](const Image& a) -> std::string {
    try {
      adjoint_estimate(s, "naive", params, a, 1, 0);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error(Image(8, 16)), "the adjoint is 8x16 but the scene's image is 16x16");
  Image nan = random_adjoint(s, 1);
  nan.set(3, 5, Color(0.0, std::nan(""), 0.0));
  EXPECT_EQ(error(nan), "the adjoint has a non-finite value at pixel (3, 5)");
}

}  // namespace vg
