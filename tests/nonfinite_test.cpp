// Non-finite samples: an emissive sphere that also reflects, seen directly against black (as other renderers'
// emitter-on-black test scenes have it: their emitters keep a default diffuse BSDF). From a point of the
// sphere, next-event estimation samples the sphere itself, and a point of the shading point's own triangle
// came out with a light cosine of 1e-17 (rounding, either sign); reparam's density of that sample is
// (plane distance)² / cos³, 0 / 0 there, and reparam and hybrid dropped 1–3 samples per image.
#include <gtest/gtest.h>

#include "estimators/reparam/hemisphere_correction.h"
#include "estimators/reparam/reparam_tracer.h"
#include "render/emitters.h"
#include "test_util.h"

namespace vg {
namespace {

Scene emitter_sphere(int size, const char* translate) {
  return load_scene_from_text(
      R"({"camera": {"look_at": {"origin": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0]}, "fov": 45,
                     "size": [)" +
          std::to_string(size) + ", " + std::to_string(size) + R"(]},
          "render": {"max_depth": 3}, "materials": {"grey": {"type": "diffuse", "albedo": 0.5}},
          "objects": {"light": {"shape": {"generator": "sphere", "subdivisions": 4}, "material": "grey",
                                "transform": {"translate": )" +
          translate + R"(, "rotate": [0, 180, 0]}, "emitter": {"type": "area", "radiance": 1}}}})",
      "emitter_sphere.json");
}

}  // namespace

// A point of an emitter's triangle sees none of that triangle's light: every sample of it is invalid,
// whatever the sign rounding gives its cosine. Before the fix 21 of these 2000 samples were valid.
TEST(NonFinite, AnEmitterSeesNoLightFromItsOwnTriangle) {
  const Scene scene = emitter_sphere(8, "[0, 0, 0]");
  const SceneState<double> state = lift<double>(scene);
  const Mesh& mesh = scene.meshes[0];
  int valid = 0, own = 0;
  for (int i = 0; i < 2000; ++i) {
    SampleRng rng(11, 0, i);
    // A point of triangle t, and emitter samples until one lands on t.
    const int t = int(rng.get(100) * mesh.triangles.size());
    const SurfaceHit<double> x = surface_point(scene, state, 0, t, rng.get(101) * 0.5, rng.get(102) * 0.5);
    for (int j = 0; j < 64; ++j) {
      const EmitterSample<double> s = sample_emitter(scene, state, x.p, SampleRng(11, i, j), 0);
      if (s.triangle != t) continue;
      ++own;
      valid += s.valid;
    }
  }
  EXPECT_GT(own, 20);
  EXPECT_EQ(valid, 0) << own << " samples on the shading point's own triangle";
}

// The sample that was non-finite (pixel (36, 46), sample 756, seed 0: reparam of light.scale at 64×64), and
// every estimator over whole images of both configurations.
TEST(NonFinite, EmitterSphereSeenDirectlyHasNoNonFiniteSample) {
  {
    const Scene scene = emitter_sphere(64, "[0, 0, 0]");
    const Parameter p = find_parameter(scene, "light.scale");
    const SceneState<Dual> state = scene_state_at<Dual>(scene, &p, Dual(0.0, 0));
    const SceneState<double> state0 = lift<double>(scene);
    const Accel accel(scene);
    const PixelFilter filter(scene.camera.filter);
    const ReparamOptions options;
    const HemisphereCorrection correction(options.kappa);
    const ReparamTracer<Dual> tracer(scene, state, state0, accel, filter, options, correction);
    uint64_t rays = 0;
    EXPECT_TRUE(all_finite(tracer.sample_pixel(36, 46, 0, 46 * 64 + 36, 756, rays)));
  }
  for (const char* translate : {"[1.25, 0, 0]", "[0, 0, 0]"}) {
    SCOPED_TRACE(translate);
    const Scene scene = emitter_sphere(24, translate);
    for (const char* param : {"light.translate.x", "light.scale"})
      for (const char* estimator : {"naive", "fd", "reparam", "edge", "hybrid"}) {
        const Parameter p = find_parameter(scene, param);
        EXPECT_EQ(test::estimate(scene, estimator, &p, 16, 1).nonfinite_total(), 0u) << estimator << " " << param;
      }
  }
}

}  // namespace vg
