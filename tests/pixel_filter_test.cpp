// Every estimator under each pixel filter (box, tent, Gaussian) against fd, on a scene whose only
// discontinuities are seen directly: a cube under a sky and a smooth sun. The pixel integral's boundary term
// is all there is, so naive misses it whatever the filter, and edge (its primary edges splatted through the
// scene's filter) and hybrid must find it. reparam weights by a ratio of filter values: it takes the tent and
// the Gaussian and refuses the box by name, and Gaussians too steep at their radius.
#include "render/pixel_filter.h"

#include <gtest/gtest.h>

#include "estimators/reparam/reparam.h"
#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {
namespace {

Scene cube_with_filter(const std::string& filter) {
  return load_scene_from_text(
      R"({"camera": {"look_at": {"origin": [0, -4, 1.5], "target": [0, 0, 0], "up": [0, 0, 1]},
    "fov": 30, "size": [32, 32], "filter": )" +
          filter + R"(}, "materials": {"red": {"type": "diffuse", "albedo": [0.8, 0.3, 0.2]}},
    "objects": {"object": {"shape": {"generator": "cube"}, "material": "red",
                           "transform": {"rotate": [25, 15, 35], "scale": 0.6}}},
    "emitters": {"sky": {"type": "constant", "radiance": 0.3},
      "sun": {"type": "vmf_directional", "direction": [0.3, -0.5, 1], "kappa": 50, "irradiance": 3}}})",
      "filters.json");
}

}  // namespace

// MAE_rel at 64 spp (reparam 256) against a 16384-spp fd reference of eps 0.01 (a third of a pixel: a wider
// step blurs the box's one-pixel-wide gradient), measured: box naive 0.141, fd 0.049, edge 0.011; tent 0.126,
// 0.056, 0.007, reparam 0.048; Gaussian 0.122, 0.063, 0.006, reparam 0.041. Edge splatting its primary
// samples through the Gaussian instead of the box reads 0.044 on the box.
TEST(PixelFilters, EveryEstimatorAgainstFdUnderEachFilter) {
  for (const char* filter :
       {R"({"type": "box"})", R"({"type": "tent", "radius": 1})", R"({"stddev": 0.5, "radius": 1.5})"}) {
    SCOPED_TRACE(filter);
    const Scene scene = cube_with_filter(filter);
    const Parameter p = find_parameter(scene, "object.translate.x");
    const Image ref = test::fd_reference_image(scene, p, 16384, 0.01);
    auto error = [&](const char* estimator, int spp) {
      return mae_rel(test::estimate(scene, estimator, &p, spp, 1, 0, 0.01).gradient(), ref);
    };
    EXPECT_GT(error("naive", 64), 0.1);
    EXPECT_LT(error("fd", 64), 0.1);
    EXPECT_LT(error("edge", 64), 0.025);
    EXPECT_LT(error("hybrid", 64), 0.025);
    if (scene.camera.filter.type == FilterType::kBox) {
      EXPECT_THROW(test::estimate(scene, "reparam", &p, 1), Unsupported);
    } else {
      EXPECT_LT(error("reparam", 256), 0.08);
    }
  }
}

// The one-line refusals name the filter and say what would do.
TEST(PixelFilters, ReparamRefusesTheBoxAndSteepGaussiansByName) {
  auto refusal = [](const std::string& filter) -> std::string {
    try {
      refuse_steep_pixel_filters(cube_with_filter(filter).camera.filter);
    } catch (const Unsupported& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(refusal(R"({"type": "box"})").find("reparam: the box pixel filter jumps at its border"),
            std::string::npos);
  const std::string narrow = refusal(R"({"stddev": 0.49, "radius": 0.5})");
  EXPECT_NE(narrow.find("gaussian (stddev 0.49, radius 0.5) falls to zero too steeply"), std::string::npos)
      << narrow;
  EXPECT_NE(narrow.find("use a radius of at least 0.862"), std::string::npos) << narrow;
  EXPECT_NE(refusal(R"({"type": "tent", "radius": 0.75})").find("use a radius of at least 1"),
            std::string::npos);
  // What reparam takes: the default Gaussian, the tent of radius 1, and the smallest radius suggested.
  EXPECT_EQ(refusal(R"({"stddev": 0.5, "radius": 1.5})"), "");
  EXPECT_EQ(refusal(R"({"type": "tent", "radius": 1})"), "");
  EXPECT_EQ(refusal(R"({"stddev": 0.49, "radius": 0.862})"), "");
  // The border slope: |f′(r)| / ∫f, 1/r² for the tent.
  EXPECT_NEAR(PixelFilter(FilterSpec{FilterType::kTent, 2.0}).border_slope(), 0.25, 1e-12);
  EXPECT_NEAR(PixelFilter(0.5, 1.5).border_slope(), 0.0547, 5e-4);
}

}  // namespace vg
