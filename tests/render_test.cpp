// Properties of whole renders: determinism across thread counts, common random numbers in fd, and the
// agreement of naive and fd where they must agree.
#include <gtest/gtest.h>

#include <cstring>

#include "metrics/error_metrics.h"
#include "render/path_tracer.h"
#include "test_util.h"

namespace vg {

namespace {
bool bitwise_equal(const Image& a, const Image& b) {
  return a.values().size() == b.values().size() &&
         std::memcmp(a.values().data(), b.values().data(), a.values().size() * sizeof(double)) == 0;
}
}  // namespace

TEST(Render, BitwiseIdenticalForOneAndTwoThreads) {
  for (const char* name : {"shadow.json", "fig3_glossy.json"}) {
    SCOPED_TRACE(name);
    Scene scene = test::small_scene(name, 24);
    const Parameter p =
        find_parameter(scene, scene.find_mesh("object") >= 0 ? "object.translate.x" : "occluder.translate.x");
    Estimate one = test::estimate(scene, "naive", &p, 4, 7, 1);
    Estimate two = test::estimate(scene, "naive", &p, 4, 7, 2);
    EXPECT_TRUE(bitwise_equal(one.primal, two.primal));
    EXPECT_TRUE(bitwise_equal(one.gradient(), two.gradient()));
    EXPECT_EQ(one.rays, two.rays);
    Estimate fd1 = test::estimate(scene, "fd", &p, 4, 7, 1), fd2 = test::estimate(scene, "fd", &p, 4, 7, 2);
    EXPECT_TRUE(bitwise_equal(fd1.gradient(), fd2.gradient()));
    // Edge's primary pass splats each wave beside the next wave's tracing, and beside the interior:
    // 24² pixels at 8 spp are 4,608 samples, two waves (a wave is at most 4,096).
    Estimate edge1 = test::estimate(scene, "edge", &p, 8, 7, 1),
             edge2 = test::estimate(scene, "edge", &p, 8, 7, 2);
    EXPECT_TRUE(bitwise_equal(edge1.gradient(), edge2.gradient()));
    EXPECT_EQ(edge1.rays, edge2.rays);
    Estimate reparam1 = test::estimate(scene, "reparam", &p, 2, 7, 1),
             reparam2 = test::estimate(scene, "reparam", &p, 2, 7, 2);
    EXPECT_TRUE(bitwise_equal(reparam1.gradient(), reparam2.gradient()));
    // Hybrid: the reparameterized render, then the same primary pass (two waves at 8 spp).
    Estimate hybrid1 = test::estimate(scene, "hybrid", &p, 8, 7, 1),
             hybrid2 = test::estimate(scene, "hybrid", &p, 8, 7, 2);
    EXPECT_TRUE(bitwise_equal(hybrid1.gradient(), hybrid2.gradient()));
    // A different seed gives a different image (the seed is really used).
    Estimate other = test::estimate(scene, "naive", &p, 4, 8, 2);
    EXPECT_FALSE(bitwise_equal(one.primal, other.primal));
  }
}

// The path tracer advances the samples of a pixel together (packets of Embree rays): each sample must come
// out as it does traced alone, up to a packet and a single ray disagreeing on a triangle edge.
template <class T>
void expect_batches_equal_single_paths(const char* name, const char* param, double min_exact) {
  SCOPED_TRACE(name);
  Scene scene = test::small_scene(name, 24);
  const Parameter p = find_parameter(scene, param);
  const Accel accel(scene);
  const SceneState<T> state = scene_state_at<T>(scene, &p, T(0.0));
  const PixelFilter filter(scene.camera.filter);
  const PathTracer<T> tracer(scene, state, accel, filter);
  int exact = 0, samples = 0, nonzero = 0;
  uint64_t rays_batch = 0, rays_single = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x) {
      const uint64_t pixel = uint64_t(y) * 24 + x;
      const SampleRng rngs[4] = {SampleRng(9, pixel, 0), SampleRng(9, pixel, 1), SampleRng(9, pixel, 2),
                                 SampleRng(9, pixel, 3)};
      Vec3<T> batch[4];
      tracer.sample_pixel(x, y, rngs, 4, batch, rays_batch);
      for (int k = 0; k < 4; ++k) {
        const Vec3<T> single = tracer.sample_pixel(x, y, rngs[k], rays_single);
        ++samples;
        if (value(single.y) != 0) ++nonzero;
        const Vec3d a = value(single), b = value(batch[k]);
        bool same = a.x == b.x && a.y == b.y && a.z == b.z;
        for (int d = 0; d < derivative_count<T>::value; ++d)
          same = same && derivative(single.y, d) == derivative(batch[k].y, d);
        if (same) ++exact;
      }
    }
  EXPECT_GE(exact, min_exact * samples) << exact << " of " << samples << " samples equal";
  EXPECT_GT(nonzero, samples / 4);  // the scene is lit where it is sampled
  EXPECT_EQ(rays_batch, rays_single);
}

TEST(Render, PathsTracedTogetherEqualPathsTracedAlone) {
  expect_batches_equal_single_paths<double>("shadow.json", "occluder.translate.x", 0.999);
  expect_batches_equal_single_paths<Dual>("shadow.json", "occluder.translate.x", 0.999);
  expect_batches_equal_single_paths<Dual>("fig3_glossy.json", "object.translate.x", 0.999);
}

// With T a Jet, paths that carry no derivative are shaded in double (render_image's
// double_where_constant): the images must be those of the all-Jet tracer up to the rounding of Jet division
// (a · (1/b), not a / b), for parameters that move a seen object (through several bounces and a
// dielectric), the receiver, the light, the camera, a material and an emitter's radiance.
TEST(Render, PathsWithoutDerivativesShadedInDoubleChangeNothing) {
  const std::pair<const char*, const char*> cases[] = {{"fig6_shadow_gi.json", "object.translate.x"},
                                                       {"fig3_dielectric.json", "object.translate.z"},
                                                       {"shadow.json", "floor.rotate.x"},
                                                       {"shadow.json", "light.translate.y"},
                                                       {"shadow.json", "camera.translate.x"},
                                                       {"shadow.json", "floor_white.albedo"},
                                                       {"shadow.json", "light.radiance"},
                                                       {"fig3_glossy.json", "object.rotate.z"}};
  for (auto [scene_name, param_name] : cases) {
    SCOPED_TRACE(std::string(scene_name) + " " + param_name);
    Scene scene = test::small_scene(scene_name, 24);
    const Parameter p = find_parameter(scene, param_name);
    const Accel accel(scene);
    const SceneState<Dual> state = scene_state_at<Dual>(scene, &p, Dual(0.0, 0));
    const TileOptions tiles;
    const RenderOutput a = render_image(scene, state, accel, 4, 3, tiles, /*double_where_constant=*/false);
    const RenderOutput b = render_image(scene, state, accel, 4, 3, tiles, /*double_where_constant=*/true);
    const test::RenderAgreement d =
        test::render_agreement(a.primal, a.derivatives[0], b.primal, b.derivatives[0]);
    EXPECT_GT(d.gradient_peak, 1e-3);  // a gradient to compare
    EXPECT_LE(d.worst, 1e-9 * std::max(d.primal_peak, d.gradient_peak))
        << "primal up to " << d.primal_peak << ", gradient " << d.gradient_peak;
    EXPECT_EQ(a.stats.rays, b.stats.rays);
    std::printf("[ measured ] %s %s: gradient up to %.4g, worst difference %.3g\n", scene_name, param_name,
                d.gradient_peak, d.worst);
  }
}

// The double shading reads the state's own values, not the scene's: a state away from θ₀, with another mesh
// moved by a constant (no derivative), renders as the all-Jet tracer renders it. (Both renders find their
// triangles in the scene's BVH and re-intersect them in the state; only the shading differs between them.)
TEST(Render, PathsShadedInDoubleUseTheStateNotTheScene) {
  Scene scene = test::small_scene("fig6_shadow_gi.json", 24);
  const Parameter p = find_parameter(scene, "object.translate.x");
  const Parameter floor = find_parameter(scene, "floor.rotate.x");
  const Accel accel(scene);
  SceneState<Dual> state = scene_state_at<Dual>(scene, &p, Dual(0.05, 0));
  apply_parameter(scene, floor, Dual(2.0), state);  // degrees, no derivative
  const TileOptions tiles;
  const RenderOutput a = render_image(scene, state, accel, 4, 3, tiles, /*double_where_constant=*/false);
  const RenderOutput b = render_image(scene, state, accel, 4, 3, tiles, /*double_where_constant=*/true);
  const test::RenderAgreement d =
      test::render_agreement(a.primal, a.derivatives[0], b.primal, b.derivatives[0]);
  EXPECT_GT(d.gradient_peak, 1e-3);
  EXPECT_LE(d.worst, 1e-12);
}

TEST(Render, NaivePrimalEqualsThePlainPathTracer) {
  Scene scene = test::small_scene("fig3_sharp.json", 16);
  const Parameter p = find_parameter(scene, "object.rotate.z");
  Estimate primal = test::estimate(scene, "none", nullptr, 4, 3);
  Estimate naive = test::estimate(scene, "naive", &p, 4, 3);
  double worst = 0;
  for (size_t i = 0; i < primal.primal.values().size(); ++i)
    worst = std::max(worst, std::abs(primal.primal.values()[i] - naive.primal.values()[i]));
  EXPECT_LT(worst, 1e-12);
}

// Radiance enters as a factor (1 + θ): with common random numbers every sample of I(θ₀ ± h) is the θ₀ sample
// times (1 ± h), so fd returns the primal image exactly (up to rounding). Without common random numbers it
// would be noise of the size of the image divided by h.
TEST(Render, FdUsesCommonRandomNumbers) {
  Scene scene = test::small_scene("shadow.json", 16);
  const Parameter p = find_parameter(scene, "light.radiance");
  Estimate fd = test::estimate(scene, "fd", &p, 8, 5, 0, 0.1);
  Estimate primal = test::estimate(scene, "none", nullptr, 8, 5);
  Estimate naive = test::estimate(scene, "naive", &p, 8, 5);
  double max_value = 0, worst_fd = 0, worst_naive = 0;
  for (size_t i = 0; i < primal.primal.values().size(); ++i) {
    max_value = std::max(max_value, primal.primal.values()[i]);
    worst_fd = std::max(worst_fd, std::abs(fd.gradient().values()[i] - primal.primal.values()[i]));
    worst_naive = std::max(worst_naive, std::abs(naive.gradient().values()[i] - primal.primal.values()[i]));
  }
  EXPECT_GT(max_value, 0.05);
  EXPECT_LT(worst_fd, 1e-9 * max_value);
  EXPECT_LT(worst_naive, 1e-12 * max_value + 1e-15);
  // The primal fd reports is the mean of the two sides: (1 + h + 1 - h) / 2 = the θ₀ image.
  EXPECT_LT(mae_rel(fd.primal, primal.primal), 1e-12);
}

// An object the camera and the light paths never reach: moving it changes no sample, so with common random
// numbers fd is exactly zero (and so is naive).
TEST(Render, FdIsExactlyZeroForAnUnseenObject) {
  const char* text = R"({
    "camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0], "up": [0, 0, 1]}, "size": [16, 16]},
    "materials": {"white": {"type": "diffuse", "albedo": 0.7}},
    "objects": {
      "floor": {"shape": {"generator": "rectangle"}, "transform": {"scale": 2}, "material": "white"},
      "hidden": {"shape": {"generator": "sphere", "subdivisions": 1}, "material": "white",
                 "transform": {"translate": [0, -50, -20]}},
      "light": {"shape": {"generator": "rectangle"}, "transform": {"translate": [0, 0, 3], "rotate": [180, 0, 0]},
                "emitter": {"type": "smooth_area", "radiance": 5}}
    }
  })";
  Scene scene = load_scene_from_text(text, "hidden.json");
  const Parameter p = find_parameter(scene, "hidden.translate.x");
  Estimate fd = test::estimate(scene, "fd", &p, 4, 1, 0, 0.01);
  Estimate naive = test::estimate(scene, "naive", &p, 4, 1);
  double max_primal = 0;
  for (double v : fd.primal.values()) max_primal = std::max(max_primal, v);
  EXPECT_GT(max_primal, 0.05);
  for (double v : fd.gradient().values()) ASSERT_EQ(v, 0.0);
  for (double v : naive.gradient().values()) ASSERT_EQ(v, 0.0);
}

TEST(Render, NoNonFiniteValuesOnShippedScenes) {
  for (const char* name : {"shadow.json", "fig3_sharp.json", "fig3_smooth.json", "fig3_shadow.json",
                           "fig3_glossy.json", "fig3_dielectric.json"}) {
    SCOPED_TRACE(name);
    Scene scene = test::small_scene(name, 16);
    for (const Parameter& p : list_parameters(scene)) {
      if (p.kind == ParamKind::kObjectRotate && p.axis != 1) continue;  // keep it quick: one rotation axis
      Estimate e = test::estimate(scene, "naive", &p, 2, 11);
      EXPECT_EQ(e.nonfinite_total(), 0u) << p.name;
      for (double v : e.gradient().values()) ASSERT_TRUE(std::isfinite(v)) << p.name;
    }
  }
}

}  // namespace vg
