// reparam on outlines seen directly that move across themselves or slide along themselves: a rectangle light
// on black, head-on, moving along x, and a lit plate moving the same way. Their left and right edges move
// across the pixels; the pixel integral's rotation must follow them over the filter's whole support
// (Gaussian σ 0.5, radius 1: a pixel whose centre is 0.8 px from an edge holds it only in its filter's tail).
// Their top and bottom edges slide along themselves: the true gradient there is zero, and a rotation that
// moves the footprint along the edge gives zero-mean noise. Before the probes spanned the whole support
// and the rotation kept only the motion across a straight edge (footprint_edge.h), the light's edges came out
// at 0.83 of fd (the columns beside them at 0.04) and its sliding rows held noise up to 0.15 of the peak at
// 1024 spp; the plate's 0.85 and 0.81, and 0.10.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "scene/parameters.h"
#include "test_util.h"

namespace vg {

namespace {

const char* kSlidingLamp =
    R"({"camera": {"look_at": {"origin": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]}, "fov": 30,
        "size": [64, 64], "filter": {"type": "gaussian", "stddev": 0.5, "radius": 1.0}},
        "render": {"max_depth": 1},
        "objects": {"lamp": {"shape": {"generator": "rectangle"}, "transform": {"scale": 0.7},
                             "emitter": {"type": "area", "radiance": 2}}}})";

// The same plate, diffuse and lit from above the frame, a still sphere shadowing part of it.
const char* kSlidingPlate =
    R"({"camera": {"look_at": {"origin": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]}, "fov": 30,
        "size": [64, 64], "filter": {"type": "gaussian", "stddev": 0.5, "radius": 1.0}},
        "render": {"max_depth": 2},
        "materials": {"white": {"type": "diffuse", "albedo": 0.7}, "grey": {"type": "diffuse", "albedo": 0.5}},
        "objects": {
          "plate": {"shape": {"generator": "rectangle"}, "transform": {"scale": 0.7}, "material": "white"},
          "occluder": {"shape": {"generator": "sphere", "subdivisions": 3},
                       "transform": {"translate": [0.2, 0.6, 1.2], "scale": 0.2}, "material": "grey"},
          "light": {"shape": {"generator": "rectangle"},
                    "transform": {"translate": [0, 1.5, 3], "rotate": [180, 0, 0], "scale": 0.6},
                    "emitter": {"type": "smooth_area", "radiance": 20, "band": 0.1}}}})";

// Red channel summed over the rows [20, 44) (the vertical edges' middle, away from the corners) of the
// columns [x0, x1).
double band_sum(const Image& g, int x0, int x1) {
  double s = 0;
  for (int y = 20; y < 44; ++y)
    for (int x = x0; x < x1; ++x) s += g.get(x, y).x;
  return s;
}

// Largest |red| over the rows [y0, y1) of the columns [20, 44) (the horizontal edges, away from the corners).
double band_max(const Image& g, int y0, int y1) {
  double m = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 20; x < 44; ++x) m = std::max(m, std::abs(g.get(x, y).x));
  return m;
}

double peak(const Image& g) {
  double m = 0;
  for (const double v : g.values()) m = std::max(m, std::abs(v));
  return m;
}

// Each moving edge as a whole (the left and the right half of the image) within 4 % of fd, naive far from
// it; the sliding edges (rows 10–21 and 42–53) within 3 % of fd's peak.
void expect_outline_matches_fd(const char* what, const Image& reparam, const Image& naive, const Image& ref) {
  const int w = ref.width();
  for (const auto& [side, x0, x1] : {std::tuple{"left", 0, w / 2}, std::tuple{"right", w / 2, w}}) {
    const double r = band_sum(reparam, x0, x1) / band_sum(ref, x0, x1);
    const double n = band_sum(naive, x0, x1) / band_sum(ref, x0, x1);
    std::printf("[ measured ] %s, %s edge, sum / fd: reparam %.4f, naive %.4f\n", what, side, r, n);
    EXPECT_NEAR(r, 1.0, 0.04) << what << ", " << side;
    EXPECT_LT(std::abs(n), 0.1) << what << ", " << side;  // naive has no boundary term here
  }
  for (const auto& [side, y0, y1] : {std::tuple{"top", 10, 22}, std::tuple{"bottom", 42, 54}}) {
    const double m = band_max(reparam, y0, y1) / peak(ref);
    std::printf("[ measured ] %s, sliding %s edge: max |reparam| / fd's peak %.4f (fd %.4f)\n", what, side, m,
                band_max(ref, y0, y1) / peak(ref));
    EXPECT_LT(m, 0.03) << what << ", " << side;
  }
}

}  // namespace

TEST(ReparamOutline, EmitterEdgesMatchFdAcrossTheFilterSupportAndAlongThemselves) {
  const Scene scene = load_scene_from_text(kSlidingLamp, "sliding_lamp.json");
  const Parameter p = find_parameter(scene, "lamp.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 4096, 1e-3);
  const Image reparam = test::estimate(scene, "reparam", &p, 1024, 1).gradient();
  const Image naive = test::estimate(scene, "naive", &p, 1024, 1).gradient();
  const int w = scene.camera.width;
  expect_outline_matches_fd("light", reparam, naive, ref);
  // The columns whose filter holds an edge only in its tail: the ones beside each edge's largest column.
  int left = 0, right = 0;
  for (int x = 0; x < w; ++x) {
    if (band_sum(ref, x, x + 1) < band_sum(ref, left, left + 1)) left = x;
    if (band_sum(ref, x, x + 1) > band_sum(ref, right, right + 1)) right = x;
  }
  for (const int x : {left - 1, left + 1, right - 1, right + 1}) {
    const double fd = band_sum(ref, x, x + 1);
    if (std::abs(fd) < 0.1 * std::abs(band_sum(ref, left, left + 1))) continue;  // no tail on this side
    const double r = band_sum(reparam, x, x + 1) / fd;
    std::printf("[ measured ] column %d (the tail of an edge), sum / fd: reparam %.4f\n", x, r);
    EXPECT_NEAR(r, 1.0, 0.1);
  }
}

TEST(ReparamOutline, PlateEdgesMatchFdAcrossAndAlongThemselves) {
  const Scene scene = load_scene_from_text(kSlidingPlate, "sliding_plate.json");
  const Parameter p = find_parameter(scene, "plate.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 4096, 1e-3);
  expect_outline_matches_fd("plate", test::estimate(scene, "reparam", &p, 1024, 1).gradient(),
                            test::estimate(scene, "naive", &p, 1024, 1).gradient(), ref);
}

}  // namespace vg
