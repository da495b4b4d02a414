// reparam against fd references on shipped scenes, at 32×32 (issue: reparam). Each case also shows naive
// failing on the same scene and parameter. The issue's bar MAE_rel < 0.05 is asserted where reparam reaches
// it at a sample count CI affords; elsewhere the bars are what was measured, with margin (see the issue
// note).
#include <gtest/gtest.h>

#include <algorithm>

#include "estimators/reference_cache.h"
#include "estimators/reparam/reparam.h"
#include "estimators/reparam/reparam_tracer.h"
#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

namespace {

struct Errors {
  double naive, reparam;
};

Errors errors(const char* scene_name, const char* param_name, int spp) {
  Scene scene = test::small_scene(scene_name, 32);
  const Parameter p = find_parameter(scene, param_name);
  const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
  Errors e{mae_rel(test::estimate(scene, "naive", &p, spp, 1).gradient(), ref),
           mae_rel(test::estimate(scene, "reparam", &p, spp, 1).gradient(), ref)};
  std::printf("[ measured ] %s %s at %d spp: naive MAE_rel %.4f, reparam %.4f\n", scene_name, param_name, spp,
              e.naive, e.reparam);
  return e;
}

// A committed reference of tests/data/reparam_accuracy/ (fd, eps 0.03, 32×32).
Image committed_reference(const std::string& name) {
  return read_exr(std::string(VISGRAD_SOURCE_DIR) + "/tests/data/reparam_accuracy/" + name + ".exr");
}

}  // namespace

TEST(ReparamIntegration, PrimarySilhouettesOfASharpObject) {
  Errors e = errors("fig3_sharp.json", "object.translate.x", 128);  // measured 0.0882 / 0.0387
  EXPECT_LT(e.reparam, 0.05);
  EXPECT_LT(e.reparam, 0.6 * e.naive);
}

TEST(ReparamIntegration, ScaleOfAnObjectAndItsShadow) {
  Errors e = errors("fig3_shadow.json", "object.scale", 128);  // measured 0.0561 / 0.0277
  EXPECT_LT(e.reparam, 0.04);
  EXPECT_LT(e.reparam, 0.6 * e.naive);
}

TEST(ReparamIntegration, ShadowOnly) {
  Errors e = errors("shadow.json", "occluder.translate.x", 128);  // measured 0.4341 / 0.11
  EXPECT_GT(e.naive, 0.3);
  EXPECT_LT(e.reparam, 0.15);
}

// The issue's bar, MAE_rel < 0.05, on four Fig. 3 scenes for a translation and a rotation or scale each, at
// 512 spp against committed 16384-spp fd references (eps 0.03; the references of experiments/
// reparam_accuracy.json, copied from its cells). Naive on the same case must be clearly worse: the ratio is
// the measured reparam / naive with margin. fig3_glossy needs 4096 spp for the bar (results/
// reparam_accuracy) and stays out of CI; shadow.json needs the emitter convolution (below).
TEST(ReparamIntegration, MeetsTheBarOnTheFig3ScenesAt512Spp) {
  struct Case {
    const char *scene, *param;
    double max_ratio;  ///< reparam / naive at most (measured ratio in the comment)
  };
  const Case cases[] = {
      {"fig3_sharp", "object.translate.x", 0.5},       // 0.0314 / 0.0882
      {"fig3_sharp", "object.rotate.z", 0.65},         // 0.0243 / 0.0477
      {"fig3_smooth", "object.translate.x", 0.5},      // 0.0348 / 0.0862
      {"fig3_smooth", "object.scale", 0.45},           // 0.0272 / 0.0893
      {"fig3_shadow", "object.translate.x", 0.45},     // 0.0275 / 0.0796
      {"fig3_shadow", "object.scale", 0.5},            // 0.0223 / 0.0561
      {"fig3_dielectric", "object.translate.x", 0.5},  // 0.0350 / 0.0875
      {"fig3_dielectric", "object.rotate.z", 0.8},     // 0.0294 / 0.0428
  };
  for (const Case& c : cases) {
    const Scene scene = test::small_scene(std::string(c.scene) + ".json", 32);
    const Parameter p = find_parameter(scene, c.param);
    const Image ref = committed_reference(std::string(c.scene) + "__" + c.param);
    const double naive = mae_rel(test::estimate(scene, "naive", &p, 512).gradient(), ref);
    const double reparam = mae_rel(test::estimate(scene, "reparam", &p, 512).gradient(), ref);
    std::printf("[ measured ] %s %s at 512 spp: naive MAE_rel %.4f, reparam %.4f\n", c.scene, c.param, naive,
                reparam);
    EXPECT_LT(reparam, 0.05) << c.scene << " " << c.param;
    EXPECT_LT(reparam, c.max_ratio * naive) << c.scene << " " << c.param;
  }
}

// shadow.json: a light 26° wide beside a large occluder, seen without it. Left as light samples, each
// sample's rotation follows the occluders the others hit, spread over the light's whole solid angle and deep
// inside the outline, which under a scale moves faster than they do (0.368 at 512 and 4096 spp alike: bias).
// Convolved over the emitter (--emitter-convolution, emitter_kernel.h) with a ring of search rays, each
// sample's rotation follows the outline near it. The issue's bar on shadow.json, at 2048 spp against
// 65536-spp references (a 16384-spp reference's own noise is 0.02–0.04 here: edge scores 0.040 against it).
TEST(ReparamIntegration, MeetsTheBarOnShadowJsonWithTheEmitterConvolution) {
  const Scene scene = test::small_scene("shadow.json", 32);
  for (const char* param : {"occluder.translate.x", "occluder.scale"}) {
    const Parameter p = find_parameter(scene, param);
    const Image ref = committed_reference(std::string("shadow__") + param + "__65536spp");
    EstimatorOptions options;
    options.reparam.emitter_convolution = true;
    const double reparam = mae_rel(test::estimate(scene, "reparam", &p, 2048, 0, options).gradient(), ref);
    const double naive = mae_rel(test::estimate(scene, "naive", &p, 2048).gradient(), ref);
    std::printf(
        "[ measured ] shadow.json %s at 2048 spp: naive %.4f, reparam with emitter convolution %.4f\n", param,
        naive, reparam);
    EXPECT_LT(reparam, 0.05) << param;  // measured 0.0381 (translate.x), 0.0272 (scale)
    EXPECT_GT(naive, 0.3) << param;     // 0.429, 0.614
  }
}

// What each piece of the emitter convolution contributes, at 512 spp on shadow.json's scale.
TEST(ReparamIntegration, EmitterConvolutionAndItsSearchRaysRemoveTheWideLightsBias) {
  const Scene scene = test::small_scene("shadow.json", 32);
  const Parameter p = find_parameter(scene, "occluder.scale");
  const Image ref = committed_reference("shadow__occluder.scale__65536spp");
  EstimatorOptions options;
  auto error = [&] { return mae_rel(test::estimate(scene, "reparam", &p, 512, 0, options).gradient(), ref); };
  const double light_samples = error();
  options.reparam.emitter_convolution = true;
  const double convolved = error();
  options.reparam.emitter_search_rays = 0;
  const double no_search = error();
  std::printf(
      "[ measured ] shadow.json occluder.scale at 512 spp: reparam as light samples %.4f, convolved "
      "%.4f, convolved without search rays %.4f\n",
      light_samples, convolved, no_search);
  EXPECT_LT(convolved, 0.5 * no_search);
  EXPECT_LT(no_search, 0.6 * light_samples);
}

// The continuous parameters stay right: radiance enters linearly, so the reference is exact at any eps.
TEST(ReparamIntegration, AgreesWithNaiveOnContinuousParameters) {
  Scene scene = test::small_scene("fig3_shadow.json", 32);
  const Parameter p = find_parameter(scene, "light.radiance");
  const Image ref = test::fd_reference_image(scene, p, 4096, 0.1);
  EXPECT_LT(mae_rel(test::estimate(scene, "reparam", &p, 64, 1).gradient(), ref), 0.05);
}

// §5.3: std across runs with and without the path-pair control variates (fig3_shadow, 16 pairs, 8 runs).
TEST(ReparamIntegration, ControlVariatesReduceVariance) {
  Scene scene = test::small_scene("fig3_shadow.json", 32);
  const Parameter p = find_parameter(scene, "object.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
  double stdev[2];
  for (int cv = 0; cv < 2; ++cv) {
    std::vector<Image> runs;
    for (int k = 0; k < 8; ++k) {
      EstimatorOptions options;
      options.reparam.control_variates = cv == 1;
      runs.push_back(test::estimate(scene, "reparam", &p, 16, uint64_t(k), options).gradient());
    }
    stdev[cv] = run_statistics(runs, ref).std_rel;
  }
  std::printf(
      "[ measured ] fig3_shadow object.translate.x std_rel: %.4f without, %.4f with control variates\n",
      stdev[0], stdev[1]);
  EXPECT_LT(stdev[1], 0.92 * stdev[0]);  // measured 0.84 and 0.82 for two seed sets
}

// Integrals that are constant in θ are evaluated in double where θ moves geometry only: the images must be
// those of the all-Jet tracer, up to the rounding of Jet division (a · (1/b), not a / b), for parameters that
// move the occluder, the receiver, the light or the camera. The all-Jet images are the same parameter's in a
// request that also asks for a material's albedo, which turns the double evaluation off (a material moves).
TEST(ReparamIntegration, IntegralsEvaluatedInDoubleChangeNothing) {
  const std::pair<const char*, const char*> cases[] = {{"shadow.json", "occluder.translate.x"},
                                                       {"shadow.json", "floor.rotate.x"},
                                                       {"shadow.json", "light.translate.y"},
                                                       {"shadow.json", "camera.translate.x"},
                                                       {"fig3_glossy.json", "object.rotate.z"}};
  for (auto [scene_name, param_name] : cases) {
    SCOPED_TRACE(std::string(scene_name) + " " + param_name);
    Scene scene = test::small_scene(scene_name, 24);
    const Parameter p = find_parameter(scene, param_name);
    const auto diffuse = std::find_if(scene.materials.begin(), scene.materials.end(),
                                      [](const Material& m) { return m.type == MaterialType::kDiffuse; });
    const Parameter albedo = find_parameter(scene, diffuse->name + ".albedo");
    const Estimate a = test::estimate(scene, "reparam", std::vector<Parameter>{p, albedo}, 4, 3);
    const Estimate b = test::estimate(scene, "reparam", &p, 4, 3, EstimatorOptions{});
    const test::RenderAgreement d = test::render_agreement(a.primal, a.gradient(), b.primal, b.gradient());
    EXPECT_GT(d.gradient_peak, 0.01);  // a gradient to compare
    EXPECT_LE(d.worst, 1e-9 * std::max(d.primal_peak, d.gradient_peak))
        << "primal up to " << d.primal_peak << ", gradient " << d.gradient_peak;
    EXPECT_EQ(a.rays, b.rays);
  }
}

TEST(ReparamIntegration, RefusesPointLightsByName) {
  const char* text = R"({
    "camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}, "size": [8, 8]},
    "materials": {"m": {"type": "diffuse"}},
    "objects": {"ball": {"shape": {"generator": "sphere", "subdivisions": 1}, "material": "m"}},
    "emitters": {"bulb": {"type": "point", "position": [1, 1, 2], "intensity": 5}}
  })";
  Scene scene = load_scene_from_text(text, "point.json");
  const Parameter p = find_parameter(scene, "ball.translate.x");
  try {
    test::estimate(scene, "reparam", &p, 1);
    FAIL() << "no refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'bulb' is a point light"), std::string::npos) << e.what();
  }
}

TEST(ReparamIntegration, NoNonFiniteValuesOnShippedScenes) {
  test::expect_finite_on_shipped_scenes("reparam");
}

// The reparameterization leaves the primal unchanged in expectation (Eq. 15: R is the identity at θ₀).
TEST(ReparamIntegration, PrimalMatchesThePlainPathTracer) {
  // (fig3_glossy's caustic paths need thousands of samples for a 1% image mean; 2048 pairs gave 1.003.)
  for (const char* name : {"fig3_shadow.json", "fig3_dielectric.json"}) {
    Scene scene = test::small_scene(name, 16);
    const Parameter p = find_parameter(scene, "object.translate.x");
    const Image plain = test::estimate(scene, "none", nullptr, 512, 2).primal;
    const Image reparam = test::estimate(scene, "reparam", &p, 256, 4).primal;
    double a = 0, b = 0;
    for (size_t i = 0; i < plain.values().size(); ++i) a += plain.values()[i], b += reparam.values()[i];
    EXPECT_NEAR(b / a, 1.0, 0.01) << name;
  }
}

}  // namespace vg
