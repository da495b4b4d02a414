// The parameters that come in thousands: albedo texels (<material>.albedo.<i>.<j>) and displacement-map
// controls (<object>.displace.<i>.<j>), on experiments/scenes/many_params.json (a 16×16 texture on the floor,
// a 16×16 displacement map on the sphere that shadows it).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "estimators/estimator.h"
#include "metrics/error_metrics.h"
#include "optimize/heightfield_stages.h"
#include "scene/parameters.h"
#include "scene/scene_loader.h"
#include "test_util.h"

namespace vg {
namespace {

double max_abs(const Image& im) {
  double m = 0;
  for (double v : im.values()) m = std::max(m, std::abs(v));
  return m;
}

double max_abs_difference(const Image& a, const Image& b) {
  double m = 0;
  for (size_t i = 0; i < a.values().size(); ++i) m = std::max(m, std::abs(a.values()[i] - b.values()[i]));
  return m;
}

std::string scene_error(const std::string& materials, const std::string& object_shape) {
  try {
    load_scene_from_text(
        R"({"camera": {"look_at": {"origin": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0]}, "size": [8, 8]},
                               "materials": )" +
            materials + R"(, "objects": {"a": {"shape": )" + object_shape + R"(, "material": "m"}}})",
        "bad.json");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(GridParameters, AreListedAndBadGridsAreRefusedByName) {
  const Scene scene = test::small_scene("many_params.json", 8);
  EXPECT_EQ(find_parameters(scene, "floor_white.albedo.*.*").size(), 256u);
  EXPECT_EQ(find_parameters(scene, "object.displace.*").size(), 256u);
  const Parameter texel = find_parameter(scene, "floor_white.albedo.3.12");
  EXPECT_EQ(texel.axis, 12 * 16 + 3);
  EXPECT_FALSE(texel.moves_discontinuity);
  EXPECT_TRUE(find_parameter(scene, "object.displace.0.15").moves_discontinuity);

  const std::string diffuse = R"({"m": {"type": "diffuse", "albedo": 0.5}})";
  const std::string sphere = R"({"generator": "sphere", "subdivisions": 1)";
  EXPECT_NE(scene_error(R"({"m": {"type": "diffuse", "albedo": {"texture": {"resolution": [0, 4]}}}})",
                        R"({"generator": "rectangle"})")
                .find("materials.m.albedo.texture.resolution"),
            std::string::npos);
  EXPECT_NE(
      scene_error(R"({"m": {"type": "diffuse", "albedo": {"texture": {"resolution": [4, 4], "value": 2}}}})",
                  R"({"generator": "rectangle"})")
          .find("value"),
      std::string::npos);
  EXPECT_NE(
      scene_error(R"({"m": {"type": "diffuse", "albedo": {"texture": {"resolution": [4, 4]}, "x": 1}}})",
                  R"({"generator": "rectangle"})")
          .find("x"),
      std::string::npos);
  EXPECT_NE(scene_error(diffuse, sphere + R"(, "displace": {"controls": [4, 4], "amplitude": 0.1}})")
                .find("not both"),
            std::string::npos);
  EXPECT_NE(scene_error(diffuse, sphere + R"(, "displace": {"controls": [1, 4]}})").find("controls"),
            std::string::npos);
  EXPECT_NE(scene_error(diffuse, sphere + R"(, "displace": {"controls": [4, 4], "scale": 0}})").find("scale"),
            std::string::npos);
  EXPECT_NE(scene_error(diffuse, R"({"generator": "cube", "displace": {"controls": [4, 4]}})").find("uv"),
            std::string::npos);
}

// Direct lighting is linear in the albedo, so fd with common random numbers is exact up to rounding: naive,
// and edge (whose boundary terms are zero for a texel, which moves no edge), must give fd's image on the same
// samples. reparam samples differently: against a converged fd reference its error must be about naive's
// noise (at most 1.5 times it; measured 0.055 against 0.078 at 64 spp). Texels 7 apart have
// disjoint bilinear footprints, so no pixel sees both.
TEST(GridParameters, TexelGradientsEqualFiniteDifferences) {
  const Scene scene = test::small_scene("many_params.json", 24);
  const std::vector<Parameter> texels = find_parameters(scene, "floor_white.albedo.[67].[67]");
  ASSERT_EQ(texels.size(), 4u);
  for (const char* estimator : {"naive", "edge"}) {
    SCOPED_TRACE(estimator);
    const Estimate e = test::estimate(scene, estimator, texels, 16, 1);
    for (size_t k = 0; k < texels.size(); ++k) {
      SCOPED_TRACE(texels[k].name);
      const Image fd = test::estimate(scene, "fd", &texels[k], 16, 1, 0, 0.05).gradient();
      ASSERT_GT(max_abs(fd), 1e-3);
      EXPECT_LE(max_abs_difference(e.gradients[k], fd), 1e-6 * max_abs(fd));
    }
  }
  // No boundary to find: reparam's error is its noise, which should be about naive's at the same spp.
  const Image ref = test::fd_reference_image(scene, texels[0], 1024, 0.05);
  const double reparam = mae_rel(test::estimate(scene, "reparam", &texels[0], 64, 1).gradient(), ref);
  const double naive = mae_rel(test::estimate(scene, "naive", &texels[0], 64, 1).gradient(), ref);
  std::printf("%s at 64 spp: MAE_rel reparam %.4f, naive %.4f\n", texels[0].name.c_str(), reparam, naive);
  EXPECT_LT(reparam, 1.5 * naive);

  const Estimate apart = test::estimate(scene, "naive",
                                        find_parameters(scene,
                                                        "floor_white.albedo.7.7,"
                                                        "floor_white.albedo.0.0"),
                                        16, 1);
  ASSERT_GT(max_abs(apart.gradients[0]), 1e-3);
  ASSERT_GT(max_abs(apart.gradients[1]), 1e-4);
  int both = 0;
  for (size_t i = 0; i < apart.gradients[0].values().size(); ++i)
    both += apart.gradients[0].values()[i] != 0 && apart.gradients[1].values()[i] != 0;
  EXPECT_EQ(both, 0);
}

// many_params.json with a coarse displacement map (4 × 3 controls: node (2, 1) lifts the half of the sphere
// around longitude 0, on its silhouette, equator included), so that the gradient is large enough for 256 spp
// to measure: against the sky it moves the silhouette, over the floor also the shadow's outline. Naive misses
// both (measured projections on fd: 0.004 against the sky, 0.19 over the floor, where the sphere's shading
// changes too), edge and hybrid (its primary edges) match fd on the silhouette (1.005, 0.991), edge on the
// shadow (0.938). Reparam's are printed, not asserted (0.62 and 0.68 here before its camera rays followed
// the silhouette point; the shadow is the emitter integral's, which follows the occluders its light samples
// hit).
Scene many_params_with(std::array<int, 2> controls, int size, bool sky) {
  nlohmann::json j = nlohmann::json::parse(read_text_file(test::scene_path("many_params.json")));
  j["objects"]["object"]["shape"]["displace"]["controls"] = controls;
  if (sky) {
    j["objects"].erase("floor");
    j["objects"].erase("light");
    j["emitters"] = {{"sky", {{"type", "constant"}, {"radiance", 1.0}}}};
  }
  j["camera"]["size"] = {size, size};
  return load_scene_from_text(j.dump(), test::scene_path("many_params.json"));
}
Scene coarse_map(bool sky) { return many_params_with({4, 3}, 24, sky); }

TEST(GridParameters, DisplacementGradientsMatchFdWhereNaiveFails) {
  struct Case {
    Scene scene;
    const char* name;
    double naive_at_most;  // what naive recovers: the sphere's shading, none of either outline
    std::vector<const char*> recovering;
  };
  for (const Case& c : {Case{coarse_map(true), "silhouette", 0.1, {"edge", "hybrid"}},
                        Case{coarse_map(false), "shadow", 0.3, {"edge"}}}) {
    SCOPED_TRACE(c.name);
    const Parameter p = find_parameter(c.scene, "object.displace.2.1");
    const Image ref = test::fd_reference_image(c.scene, p, 4096, 0.02);
    auto proj = [&](const char* estimator) {
      const double v = projection(test::estimate(c.scene, estimator, &p, 256, 1).gradient(), ref);
      std::printf("%s %s: proj %.3f\n", c.name, estimator, v);
      return v;
    };
    EXPECT_LT(std::abs(proj("naive")), c.naive_at_most);
    for (const char* estimator : c.recovering) EXPECT_NEAR(proj(estimator), 1.0, 0.15) << estimator;
    proj("reparam");
  }
}

// A local deformation's silhouette (results/README.md § Reparam on local deformations): two controls of the
// 16 × 16 map on the limb, at 128×128 (each moves about 12 pixels of outline), against the sky. The camera
// rays' rotation follows the occluder's point at the silhouette the pixel's probes bracket
// (footprint_silhouette). Following the point that a camera ray or probe hit, up to a pixel or two inside the
// outline where the bump moves the surface less, reparam recovered 0.29 and 0.27 of fd's projection here;
// now 0.86–0.98 (4 seeds). Naive's gradient has none of it.
TEST(GridParameters, ReparamFollowsALocalDeformationsSilhouette) {
  const Scene scene = many_params_with({16, 16}, 128, true);
  for (const char* control : {"object.displace.8.7", "object.displace.0.7"}) {
    SCOPED_TRACE(control);
    const Parameter p = find_parameter(scene, control);
    const Image ref = test::fd_reference_image(scene, p, 2048, 0.02);
    const double reparam = projection(test::estimate(scene, "reparam", &p, 128, 1).gradient(), ref);
    const double naive = projection(test::estimate(scene, "naive", &p, 32, 1).gradient(), ref);
    std::printf("[ measured ] %s: reparam proj %.3f, naive %.3f\n", control, reparam, naive);
    EXPECT_NEAR(reparam, 1.0, 0.15);
    EXPECT_LT(std::abs(naive), 0.1);
  }
}

// Sixteen controls in one pass equal each control's own pass (naive and reparam: the same samples, up to
// rounding), although the pass recomputes the sphere's normals once for all of them.
TEST(GridParameters, DisplacementControlsInOnePassEqualTheirOwnPasses) {
  const Scene scene = test::small_scene("many_params.json", 12);
  const std::vector<Parameter> controls = find_parameters(scene, "object.displace.*.7");
  ASSERT_EQ(controls.size(), 16u);
  for (const char* estimator : {"naive", "reparam"}) {
    SCOPED_TRACE(estimator);
    const Estimate all = test::estimate(scene, estimator, controls, 4, 2);
    for (size_t k : {size_t(0), size_t(4), size_t(15)}) {
      const Estimate one = test::estimate(scene, estimator, &controls[k], 4, 2);
      EXPECT_LE(max_abs_difference(all.gradients[k], one.gradient()),
                1e-12 * std::max(1.0, max_abs(one.gradient())))
          << controls[k].name;
    }
  }
}

// Seeding grid controls visits each vertex once (add_control_moves) instead of the mesh once per control:
// every vertex's derivative along control k is its direction times the control's hat weight there, exactly,
// for the displacement map (u wrapping) and a heightfield's grid, in Jet and in the adjoint's Sparse.
TEST(GridParameters, SeededControlsMoveEachVertexByItsHatWeight) {
  const Scene sphere = test::small_scene("many_params.json", 8);
  const int m = sphere.find_mesh("object");
  const Mesh& mesh = sphere.meshes[m];
  const DisplacementControls& dc = mesh.displacement;
  const std::vector<Parameter> controls = find_parameters(sphere, "object.displace.*.[0-3]");  // 64, rows 0–3
  ASSERT_EQ(controls.size(), 64u);
  const SceneState<Sparse> s = scene_state_seeded<Sparse>(sphere, controls);
  size_t moved = 0;
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    for (size_t k = 0; k < controls.size(); ++k) {
      const double w = control_weight(dc, controls[k].axis, dc.uv[v]);
      for (int a = 0; a < 3; ++a)
        ASSERT_EQ(derivative(s.positions[m][v][a], int(k)), dc.direction[v][a] * w)
            << "vertex " << v << " control " << k;
      moved += w > 0;
    }
  EXPECT_GT(moved, mesh.positions.size() / 8);  // rows 0–3 of 16 reach the vertices near one pole
  // A heightfield's 3 × 3 grid, in a 16-wide Jet.
  const Scene flat = flat_heightfield_scene(test::scene_path("opt_heightfield.json"), "terrain", 3);
  const int t = flat.find_mesh("terrain");
  const std::vector<Parameter> heights = find_parameters(flat, "terrain.height.*");
  ASSERT_EQ(heights.size(), 9u);
  const SceneState<Jet<16>> h = scene_state_seeded<Jet<16>>(flat, heights);
  const Mesh& tm = flat.meshes[t];
  for (size_t v = 0; v < tm.positions.size(); ++v)
    for (size_t k = 0; k < heights.size(); ++k) {
      const double w = control_weight(tm.height_controls, heights[k].axis, tm.uvs[v]);
      for (int a = 0; a < 3; ++a) ASSERT_EQ(h.positions[t][v][a].v[k], tm.height_controls.up[a] * w);
    }
}

// apply_parameters (what optimize's scene_at uses at every iterate) moves a displacement map's controls in
// one pass over the mesh and recomputes its normals once; the positions and normals are bit for bit those of
// apply_parameter on each parameter in turn (shapes, then rotations, then translations), so that a fit's
// iterates do not depend on how the scene was moved there. The controls are listed out of node order and
// with a rotation and a translation before them, as a fit's parameter list may be.
TEST(GridParameters, ApplyingParametersAtOnceEqualsApplyingThemOneByOne) {
  const Scene scene = test::small_scene("many_params.json", 8);
  std::vector<Parameter> ps = find_parameters(scene, "object.translate.x,object.rotate.z");
  std::vector<Parameter> controls = find_parameters(scene, "object.displace.*");
  std::reverse(controls.begin(), controls.end());
  ps.insert(ps.end(), controls.begin(), controls.end());
  std::vector<double> x(ps.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = 0.05 * std::sin(1.7 * double(i) + 0.3);
  SceneState<double> at_once = lift<double>(scene), one_by_one = lift<double>(scene);
  apply_parameters(scene, ps, x, at_once);
  for (size_t i = 2; i < ps.size(); ++i) apply_parameter(scene, ps[i], x[i], one_by_one);
  apply_parameter(scene, ps[1], x[1], one_by_one);  // the rotation
  apply_parameter(scene, ps[0], x[0], one_by_one);  // then the translation
  const int m = scene.find_mesh("object");
  ASSERT_EQ(at_once.positions[m].size(), one_by_one.positions[m].size());
  double moved = 0;
  for (size_t v = 0; v < at_once.positions[m].size(); ++v) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(at_once.positions[m][v][a], one_by_one.positions[m][v][a]) << "vertex " << v;
      ASSERT_EQ(at_once.normals[m][v][a], one_by_one.normals[m][v][a]) << "vertex " << v;
    }
    moved = std::max(moved, length(at_once.positions[m][v] - scene.meshes[m].positions[v]));
  }
  EXPECT_GT(moved, 0.01);  // the controls did move the mesh
  EXPECT_THROW(apply_parameters(scene, ps, std::vector<double>(2), at_once), std::invalid_argument);
}

}  // namespace vg
