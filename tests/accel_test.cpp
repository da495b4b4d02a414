// The Embree accelerator: packets against single rays, and the ray log the replay benchmarks read.
#include "scene/accel.h"

#include <gtest/gtest.h>

#include "core/rng.h"
#include "render/render_image.h"
#include "scene/parameters.h"
#include "test_util.h"

namespace vg {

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

}  // namespace vg
