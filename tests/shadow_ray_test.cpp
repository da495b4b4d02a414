// Next-event estimation against exact irradiance: a diffuse floor lit by a small rectangle light and by a
// sphere light, seen through a one-pixel camera looking straight down at one floor point. The floor's
// radiance is albedo / π · E, with E the irradiance of the emitter's actual triangles at that point
// (integrated here by quadrature). Light seen at a grazing angle is where a shadow ray that leaves the
// receiver parallel to its aim meets the emitter's own surface and counts the light as blocked.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_util.h"

namespace vg {
namespace {

constexpr double kAlbedo = 0.5, kRadiance = 10;

// A 1×1 image with a narrow field of view: the pixel's footprint on the floor is a few thousandths wide.
std::string floor_scene(double x, const std::string& light_object) {
  return R"({
    "camera": {"look_at": {"origin": [)" +
         std::to_string(x) + R"(, 0, 0.5], "target": [)" + std::to_string(x) + R"(, 0, 0], "up": [0, 1, 0]},
               "fov": 0.2, "size": [1, 1]},
    "render": {"max_depth": 2},
    "materials": {"white": {"type": "diffuse", "albedo": )" +
         std::to_string(kAlbedo) + R"(}},
    "objects": {
      "floor": {"shape": {"generator": "rectangle"}, "transform": {"scale": 20}, "material": "white"},
      "light": )" +
         light_object + R"(
    }
  })";
}

// Irradiance at point p (normal +z) from the one-sided emitter mesh of uniform radiance kRadiance: each
// triangle split into n² similar pieces, integrand at their centroids. A convex emitter sees none of its
// back faces, so facing is visibility.
double irradiance(const Mesh& light, const Vec3d& p, int n = 24) {
  double E = 0;
  for (const auto& t : light.triangles) {
    const Vec3d a = light.positions[t[0]], b = light.positions[t[1]], c = light.positions[t[2]];
    const Vec3d normal = normalize(cross(b - a, c - a));
    const double piece = 0.5 * length(cross(b - a, c - a)) / (n * n);
    const Vec3d du = (b - a) / n, dv = (c - a) / n;
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        // Upright piece (i, j), and the inverted one beside it where there is room.
        for (int flip = 0; flip < (i + j + 1 < n ? 2 : 1); ++flip) {
          const Vec3d y = flip == 0 ? a + du * (i + 1.0 / 3) + dv * (j + 1.0 / 3)
                                    : a + du * (i + 2.0 / 3) + dv * (j + 2.0 / 3);
          const Vec3d d = y - p;
          const double r2 = dot(d, d), r = std::sqrt(r2);
          const double cos_receiver = d.z / r, cos_light = -dot(normal, d) / r;
          if (cos_receiver > 0 && cos_light > 0) E += kRadiance * cos_receiver * cos_light / r2 * piece;
        }
      }
  }
  return E;
}

// The rendered floor radiance over the exact one, for each estimator's primal.
// spp for the plain path tracer; reparam, with 4 light samples a path and two paths a sample, takes a
// quarter.
void expect_floor_matches(const std::string& light_object, double x, int spp, double tolerance) {
  const Scene scene = load_scene_from_text(floor_scene(x, light_object), "shadow_ray_test.json");
  const double exact = kAlbedo / M_PI * irradiance(scene.meshes[scene.find_mesh("light")], Vec3d(x, 0, 0));
  const Parameter p = find_parameter(scene, "white.albedo");
  for (const char* estimator : {"none", "naive", "reparam"}) {
    SCOPED_TRACE(estimator);
    const bool reparam = std::string(estimator) == "reparam";
    const Estimate e = test::estimate(scene, estimator, std::string(estimator) == "none" ? nullptr : &p,
                                      reparam ? spp / 4 : spp, 3, 2);
    EXPECT_NEAR(e.primal.get(0, 0).y / exact, 1.0, tolerance) << "exact " << exact;
  }
}

}  // namespace

// A 0.1 × 0.1 light facing down at height 1, the floor point 0° to 80° from the light's normal. The old
// shadow ray (origin moved off the floor, direction unchanged) found its own light blocked from 55° on
// here: 0.0035 of the exact radiance at 55°, 0.039 at 80° (1.000 up to 50°).
TEST(ShadowRays, SmallRectangleLightMatchesExactIrradianceAtEveryAngle) {
  const std::string light = R"({"shape": {"generator": "rectangle"},
      "transform": {"translate": [0, 0, 1], "rotate": [180, 0, 0], "scale": 0.05},
      "emitter": {"type": "area", "radiance": )" +
                            std::to_string(kRadiance) + "}}";
  for (double degrees : {0.0, 30.0, 45.0, 50.0, 55.0, 60.0, 70.0, 80.0}) {
    SCOPED_TRACE(degrees);
    expect_floor_matches(light, std::tan(degrees * M_PI / 180), 32768, 0.01);
  }
}

// A sphere light of radius 0.3 whose centre is 1.5 above the floor: E = π L (R / D)² cos θ for a true sphere;
// the icosphere's own triangles give E within 0.5 % of that. Light samples near the sphere's outline arrive
// at a grazing angle, where the old shadow rays delivered 2–7.5 % too little (0.980, 0.926, 0.925 at 0°,
// 30°, 60°).
TEST(ShadowRays, SphereLightMatchesAnalyticIrradiance) {
  const double R = 0.3, h = 1.5;
  const std::string light = R"({"shape": {"generator": "sphere", "subdivisions": 5},
      "transform": {"translate": [0, 0, 1.5], "scale": 0.3},
      "emitter": {"type": "area", "radiance": )" +
                            std::to_string(kRadiance) + "}}";
  for (double degrees : {0.0, 30.0, 60.0}) {
    SCOPED_TRACE(degrees);
    const double theta = degrees * M_PI / 180, x = h * std::tan(theta), D = h / std::cos(theta);
    const Scene scene = load_scene_from_text(floor_scene(x, light), "shadow_ray_test.json");
    const double sphere = M_PI * kRadiance * (R / D) * (R / D) * std::cos(theta);
    EXPECT_NEAR(irradiance(scene.meshes[scene.find_mesh("light")], Vec3d(x, 0, 0), 6) / sphere, 1.0, 0.005);
    // Half the sphere's area faces away from the floor, so its light samples are noisier: the standard error
    // at 2^18 spp is about 0.25 %.
    expect_floor_matches(light, x, 1 << 18, 0.01);
  }
}

}  // namespace vg
