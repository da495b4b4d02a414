// The differentiable re-intersection in Jet against central differences of the same intersection in double
// at θ₀ ± h (the exact scene of finite differences).
#include "scene/reintersect.h"

#include <gtest/gtest.h>

#include "core/rng.h"
#include "render/render_image.h"
#include "scene/accel.h"
#include "scene/parameters.h"
#include "test_util.h"

namespace vg {

namespace {

struct Checked {
  double worst = 0;    // largest |jet derivative - central difference|
  double largest = 0;  // largest |derivative| seen (to show the test is not comparing zeros)
};

void compare(Checked& c, const Dual& jet, double plus, double minus, double h) {
  const double fd = (plus - minus) / (2 * h);
  c.worst = std::max(c.worst, std::abs(jet.v[0] - fd));
  c.largest = std::max(c.largest, std::abs(fd));
}
void compare(Checked& c, const Vec3<Dual>& jet, const Vec3d& plus, const Vec3d& minus, double h) {
  for (int k = 0; k < 3; ++k) compare(c, jet[k], plus[k], minus[k], h);
}

}  // namespace

TEST(Reintersect, DerivativesMatchCentralDifferences) {
  Scene scene = load_scene(test::scene_path("fig3_smooth.json"));
  Accel accel(scene);
  const int object = scene.find_mesh("object");
  const double h = 1e-6;
  for (const char* name : {"object.translate.x", "object.rotate.y", "object.scale", "camera.translate.z"}) {
    SCOPED_TRACE(name);
    const Parameter p = find_parameter(scene, name);
    SceneState<Dual> jet = scene_state_at<Dual>(scene, &p, Dual(0.0, 0));
    SceneState<double> plus = scene_state_at<double>(scene, &p, h),
                       minus = scene_state_at<double>(scene, &p, -h);
    Checked c;
    int hits = 0;
    for (int i = 0; i < 50; ++i) {
      // Rays from the camera towards points spread over the object.
      const Vec3d target =
          scene.meshes[object].centre + Vec3d(0.3 * std::sin(i * 1.3), 0.0, 0.3 * std::cos(i * 0.7));
      const Vec3d o = scene.camera.origin, d = normalize(target - o);
      RayHit rh = accel.intersect(o, d);
      if (!rh.hit() || rh.mesh != object) continue;
      ++hits;
      auto at = [&](const auto& state) {
        using T = std::decay_t<decltype(state.camera.origin.x)>;
        return reintersect(scene, state, rh.mesh, rh.triangle, state.camera.origin, Vec3<T>(d));
      };
      SurfaceHit<Dual> hj = at(jet);
      SurfaceHit<double> hp = at(plus), hm = at(minus);
      EXPECT_NEAR(hj.t.a, rh.t, 1e-4);  // the double re-intersection agrees with Embree's float hit
      compare(c, hj.t, hp.t, hm.t, h);
      compare(c, hj.b1, hp.b1, hm.b1, h);
      compare(c, hj.b2, hp.b2, hm.b2, h);
      compare(c, hj.p, hp.p, hm.p, h);
      compare(c, hj.ng, hp.ng, hm.ng, h);
      compare(c, hj.ns, hp.ns, hm.ns, h);
      compare(c, hj.u, hp.u, hm.u, h);
    }
    EXPECT_GT(hits, 20);
    EXPECT_GT(c.largest, 1e-3);
    EXPECT_LT(c.worst, 1e-5 * std::max(1.0, c.largest));
  }
}

// A triangle that nothing moves, re-intersected through its plane (reintersect_still, the emitter integrals'
// light samples), gives Möller–Trumbore's hit to rounding: distance, barycentrics, position and uv, in value
// and derivative, for a ray whose origin (camera.translate.z) and direction (a Dual turn) carry them.
TEST(Reintersect, AStillTrianglesPlaneGivesMollerTrumboresHit) {
  Scene scene = load_scene(test::scene_path("fig3_smooth.json"));
  Accel accel(scene);
  const int object = scene.find_mesh("object");
  const Parameter p = find_parameter(scene, "camera.translate.z");
  const SceneState<Dual> jet = scene_state_at<Dual>(scene, &p, Dual(0.0, 0));
  const SceneState<double> still = lift<double>(scene);
  int hits = 0;
  double largest = 0;
  for (int i = 0; i < 50; ++i) {
    const Vec3d target =
        scene.meshes[object].centre + Vec3d(0.3 * std::sin(i * 1.3), 0.0, 0.3 * std::cos(i * 0.7));
    const Vec3d o = scene.camera.origin, d = normalize(target - o);
    const RayHit rh = accel.intersect(o, d);
    if (!rh.hit() || rh.mesh != object) continue;
    ++hits;
    Vec3<Dual> dd(d);
    dd.x.v[0] = 0.3, dd.y.v[0] = -0.2 * std::cos(i * 1.0);  // a direction that turns with θ
    const SurfaceHit<Dual> a = reintersect(scene, jet, rh.mesh, rh.triangle, jet.camera.origin, dd);
    const SurfaceHit<Dual> b =
        reintersect_still(scene, jet, still, rh.mesh, rh.triangle, jet.camera.origin, dd);
    auto near = [&](const Dual& x, const Dual& y) {
      EXPECT_NEAR(x.a, y.a, 1e-12 * (1 + std::abs(x.a)));
      EXPECT_NEAR(x.v[0], y.v[0], 1e-10 * (1 + std::abs(x.v[0])));
      largest = std::max(largest, std::abs(x.v[0]));
    };
    near(a.t, b.t), near(a.b1, b.b1), near(a.b2, b.b2), near(a.u, b.u), near(a.v, b.v);
    for (int k = 0; k < 3; ++k) near(a.p[k], b.p[k]), near(a.ng[k], b.ng[k]), near(a.ns[k], b.ns[k]);
  }
  EXPECT_GT(hits, 20);
  EXPECT_GT(largest, 1e-2);  // derivatives to compare
}

}  // namespace vg
