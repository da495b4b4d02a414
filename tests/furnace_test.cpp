// White-furnace tests: a convex sphere under a constant white sky. A ray leaving the sphere's surface cannot
// hit it again, so every pixel on the sphere is exactly the directional albedo of its material (1 for a white
// diffuse sphere, whatever the path length), and the background is exactly 1. What remains is Monte Carlo
// noise (MIS between uniform-sphere sky sampling and BSDF sampling, and the pixel filter weight), which the
// tolerances below are derived from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/parallel_tiles.h"
#include "render/path_tracer.h"
#include "render/render_image.h"
#include "scene/accel.h"
#include "scene/scene_loader.h"
#include "scene/scene_state.h"

namespace vg {
namespace {

constexpr int kSize = 20;
constexpr int kSpp = 2048;
constexpr uint64_t kSeed = 0xf0a7ce;

std::string furnace_scene(const std::string& material) {
  return R"({
    "camera": {"look_at": {"origin": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0]}, "fov": 40,
               "size": [)" +
         std::to_string(kSize) + ", " + std::to_string(kSize) + R"(]},
    "render": {"spp": )" +
         std::to_string(kSpp) + R"(, "max_depth": 8},
    "materials": {"ball_material": )" +
         material + R"(},
    "objects": {"ball": {"shape": {"generator": "sphere", "subdivisions": 4}, "material": "ball_material"}},
    "emitters": {"sky": {"type": "constant", "radiance": 1}}
  })";
}

enum class PixelKind { kSphere, kBackground, kMixed };

struct FurnaceRender {
  Scene scene;
  Image image;
  std::vector<PixelKind> kind;
  std::vector<double> std_error;  ///< per pixel, of the mean of the green channel (from the same samples)
  uint64_t nonfinite = 0;
};

/// Classifies each pixel by primary rays over the whole pixel-filter footprint: on the sphere if all hit,
/// background if none does, mixed (silhouette) otherwise.
std::vector<PixelKind> classify_pixels(const Scene& scene, const Accel& accel) {
  const CameraState<double> c = camera_basis(scene.camera);
  const double r = scene.camera.filter.radius;
  std::vector<PixelKind> kind;
  for (int py = 0; py < scene.camera.height; ++py)
    for (int px = 0; px < scene.camera.width; ++px) {
      int hits = 0, total = 0;
      for (int i = 0; i <= 8; ++i)
        for (int j = 0; j <= 8; ++j) {
          const double fx = px + 0.5 + r * (i / 4.0 - 1), fy = py + 0.5 + r * (j / 4.0 - 1);
          const double sx = 2 * fx / scene.camera.width - 1, sy = 1 - 2 * fy / scene.camera.height;
          const Vec3d dir =
              normalize(c.forward + c.right * (sx * c.tan_half_fov_x) + c.up * (sy * c.tan_half_fov_y));
          hits += accel.intersect(c.origin, dir).hit() ? 1 : 0;
          ++total;
        }
      kind.push_back(hits == total ? PixelKind::kSphere
                     : hits == 0   ? PixelKind::kBackground
                                   : PixelKind::kMixed);
    }
  return kind;
}

FurnaceRender render_furnace(const std::string& material) {
  FurnaceRender fr;
  fr.scene = load_scene_from_text(furnace_scene(material), "furnace_test.json");
  const Scene& scene = fr.scene;
  EXPECT_EQ(scene.render.max_depth, 8);
  const Accel accel(scene);
  const SceneState<double> state = lift<double>(scene);
  TileOptions tiles;
  RenderOutput out = render_image<double>(scene, state, accel, kSpp, kSeed, tiles);
  fr.image = out.primal;
  fr.nonfinite = out.stats.nonfinite;
  fr.kind = classify_pixels(scene, accel);
  // The same samples again, one by one, for the standard error of each pixel.
  const PixelFilter filter(scene.camera.filter);
  const PathTracer<double> tracer(scene, state, accel, filter);
  fr.std_error.assign(size_t(kSize) * kSize, 0.0);
  for_each_pixel_parallel(kSize, kSize, tiles, [&](int x, int y) {
    const uint64_t pixel = uint64_t(y) * kSize + x;
    double s1 = 0, s2 = 0;
    uint64_t rays = 0;
    for (int s = 0; s < kSpp; ++s) {
      const double v = tracer.sample_pixel(x, y, SampleRng(kSeed, pixel, s), rays).y;
      s1 += v, s2 += v * v;
    }
    const double mean = s1 / kSpp;
    fr.std_error[pixel] = std::sqrt(std::max(0.0, s2 / kSpp - mean * mean) / kSpp);
  });
  return fr;
}

int count(const FurnaceRender& fr, PixelKind k) { return int(std::count(fr.kind.begin(), fr.kind.end(), k)); }

// Per-sample standard deviation of the diffuse white furnace at a sphere pixel, from the MIS weights: with
// c = cos θ, the sky sample (uniform sphere, pdf 1/4π) contributes 4c / (1 + 16c²) for c > 0, the BSDF sample
// (pdf c/π) 16c² / (1 + 16c²); their variances are 0.0369 and 0.0273, so σ = 0.253 per sample and 0.0056 per
// pixel at 2048 spp. A per-pixel tolerance of 3% is 5.3 σ (the image has 400 pixels); the mean over the
// ~80 full sphere pixels has σ ≈ 6e-4, and 0.3% is 5 σ. The bias from the icosphere's shading normals
// (directions above the shading but below the geometric horizon are dropped) is below 1e-3.
constexpr double kPixelTolerance = 0.03;
constexpr double kMeanTolerance = 0.003;

TEST(FurnaceTest, WhiteDiffuseSphereVanishes) {
  FurnaceRender fr = render_furnace(R"({"type": "diffuse", "albedo": 1})");
  ASSERT_GT(count(fr, PixelKind::kSphere), 50);
  ASSERT_GT(count(fr, PixelKind::kBackground), 50);
  EXPECT_EQ(fr.nonfinite, 0u);
  double sphere_sum = 0, max_dev = 0;
  int sphere_pixels = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const Color c = fr.image.get(x, y);
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(c[ch], 1.0, kPixelTolerance) << "pixel (" << x << ", " << y << ") channel " << ch;
        max_dev = std::max(max_dev, std::abs(c[ch] - 1));
      }
      if (fr.kind[y * kSize + x] == PixelKind::kSphere) sphere_sum += c.y, ++sphere_pixels;
    }
  const double sphere_mean = sphere_sum / sphere_pixels;
  EXPECT_NEAR(sphere_mean, 1.0, kMeanTolerance) << "mean over " << sphere_pixels << " sphere pixels";
  // The noise is what the MIS analysis predicts (σ ≈ 0.0056 per pixel): a broken MIS weight shows up here
  // even when the mean survives.
  double se_sum = 0;
  for (size_t p = 0; p < fr.kind.size(); ++p)
    if (fr.kind[p] == PixelKind::kSphere) se_sum += fr.std_error[p];
  EXPECT_NEAR(se_sum / sphere_pixels, 0.253 / std::sqrt(double(kSpp)), 0.0015);
  RecordProperty("max_pixel_deviation", std::to_string(max_dev));
  RecordProperty("sphere_mean", std::to_string(sphere_mean));
}

TEST(FurnaceTest, HalfAlbedoSphereIsHalf) {
  FurnaceRender fr = render_furnace(R"({"type": "diffuse", "albedo": 0.5})");
  double sum = 0, sphere_sum = 0;
  int sphere_pixels = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const Color c = fr.image.get(x, y);
      const PixelKind k = fr.kind[y * kSize + x];
      sum += c.y;
      for (int ch = 0; ch < 3; ++ch) {
        if (k == PixelKind::kSphere)
          EXPECT_NEAR(c[ch], 0.5, 0.5 * kPixelTolerance) << "sphere pixel (" << x << ", " << y << ")";
        else if (k == PixelKind::kBackground)
          EXPECT_NEAR(c[ch], 1.0, 2e-3) << "background pixel (" << x << ", " << y << ")";
        else
          EXPECT_TRUE(c[ch] > 0.5 - 0.5 * kPixelTolerance && c[ch] < 1 + 2e-3)
              << "silhouette pixel (" << x << ", " << y << ") = " << c[ch];
      }
      if (k == PixelKind::kSphere) sphere_sum += c.y, ++sphere_pixels;
    }
  EXPECT_NEAR(sphere_sum / sphere_pixels, 0.5, 0.5 * kMeanTolerance);
  const double mean = sum / (kSize * kSize);
  EXPECT_GT(mean, 0.5);
  EXPECT_LT(mean, 1.0);
}

/// A white rough conductor sphere: no pixel above 1 (single scattering only loses energy), none below
/// `floor`, and the pixels at the centre, seen almost at normal incidence, equal `albedo`, the directional
/// albedo at normal incidence from an independent 1-D integral.
void expect_conductor_furnace(const std::string& material, double albedo, double floor) {
  FurnaceRender fr = render_furnace(material);
  EXPECT_EQ(fr.nonfinite, 0u);
  double lo = 1e300, hi = -1e300;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const Color c = fr.image.get(x, y);
      const double se = fr.std_error[y * kSize + x];
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_LE(c[ch], 1 + std::max(5 * se, 2e-3)) << "pixel (" << x << ", " << y << ") se " << se;
        EXPECT_GT(c[ch], floor) << "pixel (" << x << ", " << y << ")";
        lo = std::min(lo, c[ch]), hi = std::max(hi, c[ch]);
      }
    }
  double centre = 0;
  for (int y = kSize / 2 - 1; y <= kSize / 2; ++y)
    for (int x = kSize / 2 - 1; x <= kSize / 2; ++x) {
      const double se = fr.std_error[y * kSize + x];
      EXPECT_NEAR(fr.image.get(x, y).y, albedo, 0.005 + 5 * se) << "centre pixel (" << x << ", " << y << ")";
      centre += fr.image.get(x, y).y / 4;
    }
  std::printf("[ measured ] %s: centre %.4f (expected %.4f), pixels in [%.4f, %.4f]\n", material.c_str(),
              centre, albedo, lo, hi);
  ::testing::Test::RecordProperty("min_pixel", std::to_string(lo));
  ::testing::Test::RecordProperty("max_pixel", std::to_string(hi));
}

TEST(FurnaceTest, RoughConductorSphereConservesEnergy) {
  // GGX (see BsdfEnergy): with x = t / (α² + t), t = tan² θm, E = ∫_0^{1/(1+α²)} G1(θi) dx,
  // tan² θi = 4t / (1 - t)². About 12% is lost at α = 0.3 (facets beyond 45°).
  const double a2 = 0.3 * 0.3, x_max = 1 / (1 + a2);
  const int n = 20000;
  double albedo = 0;
  for (int i = 0; i < n; ++i) {
    const double x = x_max * (i + 0.5) / n, t = a2 * x / (1 - x), tan2_i = 4 * t / ((1 - t) * (1 - t));
    albedo += 2 / (1 + std::sqrt(1 + a2 * tan2_i));
  }
  albedo *= x_max / n;
  expect_conductor_furnace(R"({"type": "roughconductor", "specular": 1, "roughness": 0.3})", albedo, 0.8);
}

TEST(FurnaceTest, BeckmannConductorSphereConservesEnergy) {
  // Beckmann: D(m) cos θm dωm = e^{−t/α²} dt / α², so with x = 1 − e^{−t/α²}, t = −α² ln(1 − x):
  // E = ∫_0^{1 − e^{−1/α²}} G1(θi) dx, G1 = 1 / (1 + Λ), Λ = (erf(a) − 1) / 2 + e^{−a²} / (2a√π),
  // a = 1 / (α tan θi). At α = 0.5 it is 0.943, where GGX's is 0.688: the render must be Beckmann's.
  const double alpha = 0.5, a2 = alpha * alpha, x_max = -std::expm1(-1 / a2);
  const int n = 20000;
  double albedo = 0;
  for (int i = 0; i < n; ++i) {
    const double x = x_max * (i + 0.5) / n, t = -a2 * std::log1p(-x), tan2_i = 4 * t / ((1 - t) * (1 - t));
    const double a = 1 / (alpha * std::sqrt(tan2_i));
    albedo += 1 / (1 + (std::erf(a) - 1) / 2 + std::exp(-a * a) / (2 * a * std::sqrt(kPi)));
  }
  albedo *= x_max / n;
  EXPECT_NEAR(albedo, 0.943, 1e-3);
  expect_conductor_furnace(
      R"({"type": "roughconductor", "specular": 1, "roughness": 0.5, "distribution": "beckmann"})", albedo,
      0.6);
}

}  // namespace
}  // namespace vg
