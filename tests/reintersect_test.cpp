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

// The reparam tracer records auxiliary hits on meshes that no parameter moves in double: the flag must name
// exactly the moved object, whichever it is.
TEST(SceneState, MovingMeshesAreTheOnesTheParameterMoves) {
  Scene scene = load_scene(test::scene_path("shadow.json"));
  for (const char* object : {"occluder", "floor", "light"}) {
    const Parameter p = find_parameter(scene, std::string(object) + ".translate.x");
    const std::vector<char> moves = moving_meshes(scene_state_at<Dual>(scene, &p, Dual(0.0, 0)));
    ASSERT_EQ(moves.size(), scene.meshes.size());
    for (size_t m = 0; m < scene.meshes.size(); ++m)
      EXPECT_EQ(bool(moves[m]), scene.meshes[m].name == object)
          << object << ": mesh " << scene.meshes[m].name;
  }
  EXPECT_EQ(moving_meshes(lift<double>(scene)), std::vector<char>(scene.meshes.size(), 0));
}

// The packet query answers what four single queries answer (the reparam tracer traces its auxiliary rays
// as packets): same triangle, same distance and barycentrics to float precision, misses and short tmax too.
TEST(Accel, PacketsOfFourFindTheHitsAndOcclusionOfSingleRays) {
  Scene scene = load_scene(test::scene_path("shadow.json"));
  const Accel accel(scene);
  const CameraState<double> cam = camera_basis(scene.camera);
  SampleRng rng(11, 0, 0);
  int hits = 0, misses = 0, compared = 0;
  for (int packet = 0; packet < 2000; ++packet) {
    const int count = 1 + packet % 4;
    Ray rays[4];
    for (int k = 0; k < count; ++k) {
      const uint32_t d = 8 * (4 * packet + k);
      const Vec3d o = packet % 2 ? cam.origin : Vec3d(4 * rng.get(d) - 2, 4 * rng.get(d + 1) - 2, 0.01);
      const double z = 2 * rng.get(d + 2) - 1, phi = 2 * kPi * rng.get(d + 3), r = std::sqrt(1 - z * z);
      rays[k] = Ray{o, Vec3d(r * std::cos(phi), r * std::sin(phi), z), 0, rng.get(d + 4) < 0.3 ? 2.0 : 1e30};
    }
    RayHit out[4];
    accel.intersect4(rays, count, out);
    bool occluded[4];
    accel.occluded4(rays, count, occluded);
    for (int k = 0; k < count; ++k) {
      const RayHit single = accel.intersect(rays[k].o, rays[k].d, rays[k].tmin, rays[k].tmax);
      ++compared;
      ASSERT_EQ(occluded[k], accel.occluded(rays[k].o, rays[k].d, rays[k].tmin, rays[k].tmax))
          << "packet " << packet << " ray " << k;
      ASSERT_EQ(occluded[k], single.hit()) << "packet " << packet << " ray " << k;
      ASSERT_EQ(out[k].hit(), single.hit()) << "packet " << packet << " ray " << k;
      if (!single.hit()) {
        ++misses;
        continue;
      }
      ++hits;
      EXPECT_EQ(out[k].mesh, single.mesh);
      EXPECT_EQ(out[k].triangle, single.triangle);
      EXPECT_NEAR(out[k].t, single.t, 1e-5 * single.t);
      EXPECT_NEAR(out[k].b1, single.b1, 1e-5);
      EXPECT_NEAR(out[k].b2, single.b2, 1e-5);
    }
  }
  EXPECT_EQ(compared, 5000);
  EXPECT_GT(hits, 1000);  // both outcomes are exercised
  EXPECT_GT(misses, 500);
}

// bench_embree.cpp's replay/* cast exactly the rays a render cast, from the Accel's log: the log must hold
// every ray the render counted (closest-hit and occlusion calls both), and nothing once it is switched off.
TEST(Accel, RayLogHoldsEveryRayARenderCasts) {
  Scene scene = load_scene(test::scene_path("shadow.json"));
  scene.camera.width = scene.camera.height = 16;
  Accel accel(scene);
  TileOptions tiles;
  tiles.threads = 2;
  RayLog log;
  accel.log_rays_into(&log);
  const RenderOutput out = render_image(scene, lift<double>(scene), accel, 4, 0, tiles);
  accel.log_rays_into(nullptr);
  uint64_t logged = 0, occlusion = 0, from_camera = 0;
  for (const RayLog::Call& c : log.calls) {
    ASSERT_GE(c.count, 1);
    ASSERT_LE(c.count, 4);
    logged += uint64_t(c.count);
    if (c.occluded) occlusion += uint64_t(c.count);
    for (int k = 0; k < c.count; ++k) from_camera += length(c.rays[k].o - scene.camera.origin) == 0 ? 1 : 0;
  }
  EXPECT_EQ(logged, out.stats.rays);
  EXPECT_EQ(log.ray_count(), logged);
  EXPECT_EQ(from_camera, 16u * 16 * 4);  // one camera ray per sample
  EXPECT_GT(occlusion, logged / 5);      // the shadow rays are in it too
  const size_t calls = log.calls.size();
  render_image(scene, lift<double>(scene), accel, 4, 0, tiles);
  EXPECT_EQ(log.calls.size(), calls);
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

}  // namespace vg
