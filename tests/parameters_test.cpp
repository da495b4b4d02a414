// Each parameter's tangent (the Jet derivative of apply_parameter) against central differences of the exact
// apply(θ), and the parameter list itself.
#include "scene/parameters.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace vg {

namespace {

double max_abs_diff(const Vec3<Dual>& jet, const Vec3d& plus, const Vec3d& minus, double h) {
  double m = 0;
  for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(jet[c].v[0] - (plus[c] - minus[c]) / (2 * h)));
  return m;
}

// Largest |tangent - central difference| over everything the state holds.
double tangent_error(const Scene& scene, const Parameter& p) {
  const double h = 1e-5;
  SceneState<Dual> jet = scene_state_at<Dual>(scene, &p, Dual(0.0, 0));
  SceneState<double> plus = scene_state_at<double>(scene, &p, h),
                     minus = scene_state_at<double>(scene, &p, -h);
  double err = 0;
  for (size_t m = 0; m < jet.positions.size(); ++m) {
    for (size_t i = 0; i < jet.positions[m].size(); ++i)
      err = std::max(err, max_abs_diff(jet.positions[m][i], plus.positions[m][i], minus.positions[m][i], h));
    for (size_t i = 0; i < jet.normals[m].size(); ++i)
      err = std::max(err, max_abs_diff(jet.normals[m][i], plus.normals[m][i], minus.normals[m][i], h));
  }
  for (size_t i = 0; i < jet.materials.size(); ++i) {
    err = std::max(
        err, max_abs_diff(jet.materials[i].albedo, plus.materials[i].albedo, minus.materials[i].albedo, h));
    err = std::max(err, std::abs(jet.materials[i].roughness.v[0] -
                                 (plus.materials[i].roughness - minus.materials[i].roughness) / (2 * h)));
  }
  for (size_t i = 0; i < jet.emitters.size(); ++i) {
    err = std::max(err, max_abs_diff(jet.emitters[i].radiance, plus.emitters[i].radiance,
                                     minus.emitters[i].radiance, h));
    err = std::max(err, max_abs_diff(jet.emitters[i].position, plus.emitters[i].position,
                                     minus.emitters[i].position, h));
  }
  err = std::max(err, max_abs_diff(jet.camera.origin, plus.camera.origin, minus.camera.origin, h));
  return err;
}

const char* kPointLightScene = R"({
  "camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}, "size": [8, 8]},
  "materials": {"m": {"type": "roughconductor", "roughness": 0.2}},
  "objects": {"ball": {"shape": {"generator": "sphere", "subdivisions": 1}, "material": "m",
                       "transform": {"translate": [0.3, 0.2, 0.1], "rotate": [10, 20, 30]}}},
  "emitters": {"bulb": {"type": "point", "position": [1, 1, 2], "intensity": 5}}
})";

}  // namespace

TEST(Parameters, EveryTangentMatchesCentralDifferencesOfApply) {
  for (const Scene& scene :
       {load_scene(test::scene_path("shadow.json")), load_scene(test::scene_path("fig3_glossy.json")),
        load_scene_from_text(kPointLightScene, "point.json")}) {
    for (const Parameter& p : list_parameters(scene)) {
      SCOPED_TRACE(scene.path + " " + p.name);
      // Rotations are in degrees: the tangent is π/180 per degree, still exact to ~1e-9 here.
      EXPECT_LT(tangent_error(scene, p), 1e-6);
    }
  }
}

TEST(Parameters, TangentsAreNotTriviallyZero) {
  Scene scene = load_scene(test::scene_path("shadow.json"));
  // Rotation about z of the occluder moves its vertices at |ω × (v - c)| = (π/180) r for the equator.
  Parameter p = find_parameter(scene, "occluder.rotate.z");
  SceneState<Dual> jet = scene_state_at<Dual>(scene, &p, Dual(0.0, 0));
  const int m = scene.find_mesh("occluder");
  double max_speed = 0;
  for (const auto& v : jet.positions[m]) max_speed = std::max(max_speed, std::hypot(v.x.v[0], v.y.v[0]));
  EXPECT_NEAR(max_speed, kPi / 180 * 0.5, 1e-3 * 0.5 * kPi / 180);
}

TEST(Parameters, ListMarksWhatMovesDiscontinuities) {
  Scene scene = load_scene(test::scene_path("shadow.json"));
  EXPECT_TRUE(find_parameter(scene, "occluder.translate.x").moves_discontinuity);
  EXPECT_TRUE(find_parameter(scene, "occluder.rotate.y").moves_discontinuity);
  EXPECT_TRUE(find_parameter(scene, "occluder.scale").moves_discontinuity);
  EXPECT_TRUE(find_parameter(scene, "camera.translate.z").moves_discontinuity);
  EXPECT_FALSE(find_parameter(scene, "floor_white.albedo").moves_discontinuity);
  EXPECT_FALSE(find_parameter(scene, "light.radiance").moves_discontinuity);
}

TEST(Parameters, UnknownNameIsAClearError) {
  Scene scene = load_scene(test::scene_path("shadow.json"));
  try {
    find_parameter(scene, "occluder.translate.w");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("occluder.translate.w"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("occluder.translate.x"), std::string::npos);  // suggests
  }
}

}  // namespace vg
