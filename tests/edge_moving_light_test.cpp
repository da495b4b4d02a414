// Edge sampling on moving uniform area lights. Next-event estimation samples a light over its surface, whose
// border moves with it, so the interior term already carries that part of the light's motion; only the
// BSDF-sampled share of the light's own outline is a boundary term left to the secondary pass (its MIS
// weight). Counting the whole outline there read 1.93× fd's gradient on the first scene. The outline of an
// occluder in front of a light jumps for both strategies and is counted whole (the last test).
#include <gtest/gtest.h>

#include <numeric>
#include <string>

#include "metrics/error_metrics.h"
#include "scene/parameters.h"
#include "test_util.h"

namespace vg {

namespace {

double sum_of(const Image& g) { return std::accumulate(g.values().begin(), g.values().end(), 0.0); }

// Sum and projection of an estimate on the reference, printed.
struct Agreement {
  double sum_ratio, proj;
};
Agreement agreement(const char* what, const Image& g, const Image& ref) {
  const Agreement a{sum_of(g) / sum_of(ref), projection(g, ref)};
  std::printf("[ measured ] %s: sum / fd %.4f, projection %.4f\n", what, a.sum_ratio, a.proj);
  return a;
}

// edge and naive at 256 spp against an fd reference of 4096 spp with step eps.
struct EdgeAndNaive {
  Agreement edge, naive;
};
EdgeAndNaive edge_and_naive(const std::string& what, const Scene& scene, const Parameter& p, double eps) {
  const Image ref = test::fd_reference_image(scene, p, 4096, eps);
  const Agreement edge =
      agreement((what + ", edge 256 spp").c_str(), test::estimate(scene, "edge", &p, 256, 1).gradient(), ref);
  return {edge, agreement((what + ", naive 256 spp").c_str(),
                          test::estimate(scene, "naive", &p, 256, 1).gradient(), ref)};
}

}  // namespace

// The issue's scene: a diffuse floor lit by a uniform rectangle light outside the frame, the light moving
// along x, nothing in the way. naive lacks only the BSDF-sampled share of the light's outline (~7 %).
TEST(EdgeMovingLight, UniformLightOverAFloorMatchesFd) {
  const Scene scene = test::small_scene("stab_moving_uniform_light.json", 32);
  const auto [edge, naive] =
      edge_and_naive("floor, lamp.translate.x", scene, find_parameter(scene, "lamp.translate.x"), 0.01);
  EXPECT_NEAR(edge.sum_ratio, 1.0, 0.03);
  EXPECT_NEAR(edge.proj, 1.0, 0.03);
  EXPECT_LT(naive.sum_ratio, 0.96);  // the missing share, larger than edge's tolerance
}

// A small plate and the light that lights it moving together (the sum of both parameters' gradients is the
// gradient of moving both), on the plate's interior, away from its own outline's primary term.
TEST(EdgeMovingLight, PlateAndLightMovingTogetherMatchFdInsideThePlate) {
  const Scene scene = load_scene_from_text(
      R"({"camera": {"look_at": {"origin": [0, 0, 3], "target": [0, 0, 0], "up": [0, 1, 0]}, "fov": 30,
          "size": [32, 32], "filter": {"type": "gaussian", "stddev": 0.5, "radius": 1.5}},
          "render": {"max_depth": 2}, "materials": {"grey": {"type": "diffuse", "albedo": 0.6}},
          "objects": {"plate": {"shape": {"generator": "rectangle"}, "transform": {"scale": 0.55},
                                "material": "grey"},
                      "lamp": {"shape": {"generator": "rectangle"},
                               "transform": {"translate": [1.1, 0, 0.5], "rotate": [180, 0, 0], "scale": 0.3},
                               "emitter": {"type": "area", "radiance": 10}}}})",
      "plate.json");
  const std::vector<Parameter> params = {find_parameter(scene, "plate.translate.x"),
                                         find_parameter(scene, "lamp.translate.x")};
  const Estimate edge = test::estimate(scene, "edge", params, 256, 1);
  const Estimate naive = test::estimate(scene, "naive", params, 256, 1);
  // Pixels at least 4 away from any pixel that does not see the plate: the filter (radius 1.5) spreads
  // the outline's term over 2.
  const Image& primal = edge.primal;
  const int w = primal.width(), h = primal.height(), margin = 4;
  auto inside = [&](int x, int y) {
    for (int dy = -margin; dy <= margin; ++dy)
      for (int dx = -margin; dx <= margin; ++dx) {
        const int u = x + dx, v = y + dy;
        if (u < 0 || v < 0 || u >= w || v >= h || !(primal.get(u, v).x > 0)) return false;
      }
    return true;
  };
  Image ref(w, h), g_edge(w, h), g_naive(w, h);
  const Image ref_plate = test::fd_reference_image(scene, params[0], 4096, 0.01);
  const Image ref_lamp = test::fd_reference_image(scene, params[1], 4096, 0.01);
  int count = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!inside(x, y)) continue;
      ++count;
      ref.set(x, y, ref_plate.get(x, y) + ref_lamp.get(x, y));
      g_edge.set(x, y, edge.gradients[0].get(x, y) + edge.gradients[1].get(x, y));
      g_naive.set(x, y, naive.gradients[0].get(x, y) + naive.gradients[1].get(x, y));
    }
  std::printf("[ measured ] %d interior pixels of the plate\n", count);
  ASSERT_GT(count, 60);
  // Inside the plate (where edge read 2.0× fd), and over the whole image, whose plate outline naive misses.
  const Agreement inner = agreement("plate and lamp together, inside the plate, edge", g_edge, ref);
  agreement("plate and lamp together, inside the plate, naive", g_naive, ref);
  Image whole_ref = ref_plate, whole_edge = edge.gradients[0], whole_naive = naive.gradients[0];
  whole_ref += ref_lamp, whole_edge += edge.gradients[1], whole_naive += naive.gradients[1];
  const Agreement whole = agreement("plate and lamp together, whole image, edge", whole_edge, whole_ref);
  const Agreement whole_n = agreement("plate and lamp together, whole image, naive", whole_naive, whole_ref);
  EXPECT_NEAR(inner.sum_ratio, 1.0, 0.03);
  EXPECT_NEAR(inner.proj, 1.0, 0.03);
  EXPECT_NEAR(whole.proj, 1.0, 0.05);
  EXPECT_LT(whole_n.proj, 0.5);
}

// A small uniform sphere light moving over a floor, a sphere's shadow under it: the light's outline is its
// silhouette seen from each shading point, a closed emitter's.
TEST(EdgeMovingLight, UniformSphereLightMatchesFd) {
  const Scene scene = test::small_scene("stab_small_uniform_light.json", 32);
  const Parameter p = find_parameter(scene, "light.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 8192, 0.01);
  const Image g_edge = test::estimate(scene, "edge", &p, 2048, 1).gradient();
  const Agreement edge = agreement("sphere light, light.translate.x, edge 2048 spp", g_edge, ref);
  const Agreement naive = agreement("sphere light, light.translate.x, naive 256 spp",
                                    test::estimate(scene, "naive", &p, 256, 1).gradient(), ref);
  const double mae = mae_rel(g_edge, ref);
  std::printf("[ measured ] sphere light, edge 2048 spp: MAE_rel %.4f\n", mae);
  // The penumbra's two sides cancel in the sum: the projection and MAE_rel say it.
  EXPECT_NEAR(edge.proj, 1.0, 0.15);  // measured 1.087 (4 runs: 1.012; whole outline counted: 1.22)
  // whole outline counted: 0.58 (4 runs of 2048 spp), measured 0.044
  EXPECT_LT(mae, 0.1);
  EXPECT_LT(naive.proj, 0.1);
}

// The case edge handled before: a still uniform light seen through a moving occluder's silhouette, whose
// outline jumps for both strategies and is counted whole.
TEST(EdgeMovingLight, StillLightThroughAMovingOccluderStillMatchesFd) {
  const Scene scene = test::small_scene("stab_uniform_light.json", 32);
  const auto [edge, naive] = edge_and_naive("still light, object.translate.x", scene,
                                            find_parameter(scene, "object.translate.x"), 0.03);
  EXPECT_NEAR(edge.proj, 1.0, 0.05);
  EXPECT_LT(naive.proj, 0.3);
}

}  // namespace vg
