// reparam on the outline of a uniform emitter seen directly: a rectangle light on black, head-on, moving
// along x. Its left and right edges move across the pixels; the pixel integral's rotation must follow them
// over the filter's whole support (Gaussian σ 0.5, radius 1: a pixel whose centre is 0.8 px from an edge
// holds it only in its filter's tail). The probes that help find the edge once reached 0.675 r only: the
// column next to each edge got 0.04 of fd's gradient and each edge as a whole 0.83.
#include <gtest/gtest.h>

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

// Red channel summed over the rows [20, 44) (the vertical edges' middle, away from the corners) of the
// columns [x0, x1).
double band_sum(const Image& g, int x0, int x1) {
  double s = 0;
  for (int y = 20; y < 44; ++y)
    for (int x = x0; x < x1; ++x) s += g.get(x, y).x;
  return s;
}

}  // namespace

TEST(ReparamEmitterOutline, MovingEdgesMatchFdAcrossTheFilterSupport) {
  const Scene scene = load_scene_from_text(kSlidingLamp, "sliding_lamp.json");
  const Parameter p = find_parameter(scene, "lamp.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 4096, 1e-3);
  const Image reparam = test::estimate(scene, "reparam", &p, 1024, 1).gradient();
  const Image naive = test::estimate(scene, "naive", &p, 1024, 1).gradient();
  const int w = scene.camera.width;
  // Each moving edge as a whole (the left and the right half of the image).
  for (const auto& [name, x0, x1] : {std::tuple{"left", 0, w / 2}, std::tuple{"right", w / 2, w}}) {
    const double r = band_sum(reparam, x0, x1) / band_sum(ref, x0, x1);
    const double n = band_sum(naive, x0, x1) / band_sum(ref, x0, x1);
    std::printf("[ measured ] %s edge, sum / fd: reparam %.4f, naive %.4f\n", name, r, n);
    EXPECT_NEAR(r, 1.0, 0.04);
    EXPECT_LT(std::abs(n), 0.1);  // naive has no boundary term here
  }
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

}  // namespace vg
