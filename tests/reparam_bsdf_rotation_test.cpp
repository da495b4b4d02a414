// The rotation of a BSDF integral's sample 0 (reparam_context.h rotation_of_sample0): none where the other
// rays met one plane of one object, the occluder's motion otherwise; and what that does to the spread of a
// scene of many diffuse bounces, where every vertex is a convolved integral.
#include <gtest/gtest.h>

#include <vector>

#include "estimators/reparam/reparam_context.h"
#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

namespace {

using Hit = AuxHit<Dual>;

// A hit at p with unit normal n on `object`, moving with velocity v.
Hit hit_at(int object, const Vec3d& p, const Vec3d& n, const Vec3d& v) {
  Hit h;
  h.hit = true, h.object = object;
  for (int i = 0; i < 3; ++i) h.p[i] = Dual(p[i]), h.p[i].v[0] = v[i], h.n[i] = Dual(n[i]);
  return h;
}

double derivative_norm(const Vec3<Dual>& w) {
  return std::sqrt(w.x.v[0] * w.x.v[0] + w.y.v[0] * w.y.v[0] + w.z.v[0] * w.z.v[0]);
}

}  // namespace

// x moves along x (a point on a moving object); the kernel's rays meet a still wall z = 3.
TEST(ReparamBsdfRotation, NoneWhereTheOtherRaysMeetOnePlane) {
  Vec3<Dual> x;
  x.x = Dual(0.0), x.x.v[0] = 1.0, x.y = Dual(0.0), x.z = Dual(0.0);
  const Vec3d up(0, 0, -1), still(0.0);
  const Vec3<Dual> mu0(Vec3d(0.02, 0.01, 1.0) / length(Vec3d(0.02, 0.01, 1.0)));
  // Sample 0 itself met another object: it does not take part in the choice (others()).
  std::vector<Hit> wall = {hit_at(7, {0.0, 0.0, 2.0}, up, still), hit_at(1, {0.05, 0.0, 3.0}, up, still),
                           hit_at(1, {0.0, 0.05, 3.0}, up, still), hit_at(1, {-0.04, -0.03, 3.0}, up, still)};
  EXPECT_EQ(derivative_norm(rotation_of_sample0<Dual>(x, wall).apply(mu0)), 0.0);
  // One of them on another object: an edge lies between them, and the rotation follows the occluder.
  std::vector<Hit> edge = wall;
  edge[3] = hit_at(2, {-0.04, -0.03, 2.5}, up, still);
  EXPECT_GT(derivative_norm(rotation_of_sample0<Dual>(x, edge).apply(mu0)), 0.1);
  // On one object but not one plane (a crease between them): followed too.
  std::vector<Hit> crease = wall;
  crease[3] = hit_at(1, {-0.04, -0.03, 3.0}, normalize(Vec3d(0.5, 0, -1)), still);
  EXPECT_GT(derivative_norm(rotation_of_sample0<Dual>(x, crease).apply(mu0)), 0.1);
}

// stab_many_bounces (8 diffuse bounces between a floor and a wall, the object translating): following a
// point of a wall the kernel sees whole gave its vMF weight a derivative κ (μ − ω) · ∂(Rμ) at every bounce
// from a moving vertex on, which the pair's control variate does not cancel. Measured at 24×24, 16 spp,
// 8 runs: std_rel 0.398 and one pixel at 78× the reference's peak before, 0.114 and 2.2 after; naive
// projects 0.06 of the reference (it misses the boundary term), reparam 0.92.
TEST(ReparamBsdfRotation, ManyBouncesSpreadStaysSmall) {
  const Scene scene = test::small_scene("stab_many_bounces.json", 24);
  const Parameter p = find_parameter(scene, "object.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 4096, 1e-3);
  std::vector<Image> runs;
  for (int k = 0; k < 8; ++k)
    runs.push_back(test::estimate(scene, "reparam", &p, 16, uint64_t(k)).gradient());
  const RunStatistics s = run_statistics(runs, ref);
  const double naive_projection = projection(test::estimate(scene, "naive", &p, 16, 0).gradient(), ref);
  std::printf("[ measured ] stab_many_bounces reparam std_rel %.4f max_rel %.3g proj %.3f; naive proj %.3f\n",
              s.std_rel, s.max_rel, s.projection, naive_projection);
  EXPECT_LT(s.std_rel, 0.2);
  EXPECT_LT(s.max_rel, 10.0);
  EXPECT_GT(s.projection, 0.8);
  EXPECT_LT(naive_projection, 0.3);
}

}  // namespace vg
