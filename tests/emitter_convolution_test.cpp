// The convolution of emitter integrals over the emitter's uv square (emitter_kernel.h,
// --emitter-convolution): the plane and kernel it rests on, the primal it must keep, and the wide-light
// shadow it exists for.
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/reparam/emitter_kernel.h"
#include "metrics/error_metrics.h"
#include "scene/shapes.h"
#include "test_util.h"

namespace vg {

namespace {

Mesh mesh_of(const ShapeData& s, const Vec3d& scale, double angle, const Vec3d& shift) {
  Mesh m;
  for (const Vec3d& p : s.positions) {
    const Vec3d q(p.x * scale.x, p.y * scale.y, p.z * scale.z);
    // A rotation about the x axis, then a shift: any rigid placement of a scaled rectangle.
    m.positions.push_back(Vec3d(q.x, q.y * std::cos(angle) - q.z * std::sin(angle),
                                q.y * std::sin(angle) + q.z * std::cos(angle)) +
                          shift);
  }
  m.uvs = s.uvs;
  m.triangles = s.triangles;
  return m;
}

Estimate reparam_estimate(const Scene& scene, const Parameter& p, int spp, uint64_t seed, bool convolve) {
  EstimatorOptions options;
  options.reparam.emitter_convolution = convolve;
  return test::estimate(scene, "reparam", &p, spp, seed, options);
}

}  // namespace

TEST(EmitterConvolution, PlaneOfARectangleMapsUvAndRays) {
  const Mesh m = mesh_of(make_rectangle(), Vec3d(0.8, 0.3, 1), 2.5, Vec3d(0.1, 0.2, 3.5));
  const auto plane = EmitterPlane::of(m, m.positions);
  ASSERT_TRUE(plane.has_value());
  for (size_t i = 0; i < m.positions.size(); ++i)
    EXPECT_LT(length(plane->point(m.uvs[i].x, m.uvs[i].y) - m.positions[i]), 1e-12);
  EXPECT_NEAR(plane->area, 4 * 0.8 * 0.3, 1e-12);
  // A ray towards a point of the plane finds that point's uv, distance and cosine.
  const Vec3d x0(0.3, -0.4, 0.2), y = plane->point(0.3, 0.7);
  double u, v, t, cos;
  ASSERT_TRUE(plane->trace(x0, normalize(y - x0), u, v, t, cos));
  EXPECT_NEAR(u, 0.3, 1e-12);
  EXPECT_NEAR(v, 0.7, 1e-12);
  EXPECT_NEAR(t, length(y - x0), 1e-12);
  EXPECT_NEAR(cos, std::abs(dot(plane->normal, normalize(y - x0))), 1e-12);
  // A disk has no affine uv over the square: refused.
  const Mesh disk = mesh_of(make_disk(16, 2), Vec3d(1, 1, 1), 0, Vec3d(0, 0, 0));
  EXPECT_FALSE(EmitterPlane::of(disk, disk.positions).has_value());
}

TEST(EmitterConvolution, KernelIsNormalisedAndCIsItsMassOverTheSquare) {
  const Mesh m = mesh_of(make_rectangle(), Vec3d(1.0, 0.5, 1), 0, Vec3d(0, 0, 0));
  const EmitterPlane plane = *EmitterPlane::of(m, m.positions);
  const UvKernel k(plane, 0.12);  // σ_u 0.06, σ_v 0.12 over the 2 × 1 rectangle
  // Midpoint quadrature over u_o: ∫_[0,1]² k(uv | u_o) du_o = C(uv), inside, at the border and outside.
  const int n = 1000;
  for (const Vec2d uv :
       {Vec2d(0.5, 0.5), Vec2d(0.0, 0.3), Vec2d(1.02, 0.5), Vec2d(-0.05, -0.05), Vec2d(0.97, 0.9)}) {
    double sum = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) sum += k.density(uv.x, uv.y, (i + 0.5) / n, (j + 0.5) / n);
    sum /= double(n) * n;
    EXPECT_NEAR(sum, k.mass_over_square(uv.x, uv.y), 2e-4) << uv.x << ", " << uv.y;
  }
  EXPECT_NEAR(k.mass_over_square(0.5, 0.5), 1.0, 1e-4);
  EXPECT_NEAR(k.mass_over_square(0.0, 0.5), 0.5, 1e-4);  // half the kernel past the border
  // Its samples are distributed as its density: the sample mean and variance per axis.
  double su = 0, su2 = 0, sv2 = 0;
  const int draws = 200000;
  for (int i = 0; i < draws; ++i) {
    double u, v;
    k.sample(0.4, 0.6, (i + 0.5) / draws, std::fmod(0.6180339887 * i, 1.0), u, v);
    su += u, su2 += (u - 0.4) * (u - 0.4), sv2 += (v - 0.6) * (v - 0.6);
  }
  EXPECT_NEAR(su / draws, 0.4, 1e-3);
  EXPECT_NEAR(std::sqrt(su2 / draws), 0.06, 1e-3);
  EXPECT_NEAR(std::sqrt(sv2 / draws), 0.12, 2e-3);
  // C in the scalar type: its derivative is that of the erf product.
  const double h = 1e-6, u0 = 0.03;
  Dual u(u0);
  u.v[0] = 1;
  const Dual c = k.mass_over_square(u, Dual(0.4));
  EXPECT_NEAR(c.v[0], (k.mass_over_square(u0 + h, 0.4) - k.mass_over_square(u0 - h, 0.4)) / (2 * h), 1e-6);
}

// Eq. 16–18 hold with C: the convolution moves no light, unlike a kernel left unnormalised at the border.
TEST(EmitterConvolution, KeepsThePrimal) {
  Scene scene = test::small_scene("shadow.json", 16);
  const Parameter p = find_parameter(scene, "occluder.scale");
  const Image plain = test::estimate(scene, "none", nullptr, 1024, 2).primal;
  const Image convolved = reparam_estimate(scene, p, 512, 4, true).primal;
  double a = 0, b = 0;
  for (size_t i = 0; i < plain.values().size(); ++i) a += plain.values()[i], b += convolved.values()[i];
  std::printf("[ measured ] shadow.json primal with emitter convolution / plain: %.4f\n", b / a);
  EXPECT_NEAR(b / a, 1.0, 0.01);
}

// A disk is not a rectangle: its emitter integrals stay plain light samples, bit for bit.
TEST(EmitterConvolution, LeavesScenesWithOtherEmittersAsTheyWere) {
  Scene scene = load_scene_from_text(R"({
    "camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}, "size": [8, 8]},
    "materials": {"white": {"type": "diffuse", "albedo": 0.5}},
    "objects": {
      "floor": {"shape": {"generator": "rectangle"}, "material": "white"},
      "box": {"shape": {"generator": "cube"}, "material": "white",
              "transform": {"translate": [0, 0, 1], "scale": 0.3}},
      "lamp": {"shape": {"generator": "disk"}, "emitter": {"type": "smooth_area", "radiance": 5},
               "transform": {"translate": [0, 0, 3], "rotate": [180, 0, 0]}}}})",
                                     "disk_light.json");
  const Parameter p = find_parameter(scene, "box.translate.x");
  const Estimate on = reparam_estimate(scene, p, 4, 0, true), off = reparam_estimate(scene, p, 4, 0, false);
  EXPECT_EQ(on.gradient().values(), off.gradient().values());
  EXPECT_EQ(on.rays, off.rays);
}

}  // namespace vg
