// Heightfield height controls (<object>.height.i.j) and the coarse-to-fine machinery of `visgrad optimize`'s
// heightfield problem: what a control moves, that its tangent is the derivative of what it moves (normals
// included), that a stage's surface carries over to the next grid exactly, and the surface error.
#include <gtest/gtest.h>

#include <random>

#include "optimize/heightfield_stages.h"
#include "optimize/scene_at.h"
#include "test_util.h"

namespace vg {

namespace {

const std::string kScene = test::scene_path("opt_heightfield.json");

// The flat terrain with n × n controls, at 8×8 pixels.
Scene flat(int n) {
  Scene s = flat_heightfield_scene(kScene, "terrain", n);
  s.camera.width = s.camera.height = 8;
  return s;
}

int terrain(const Scene& s) { return s.find_mesh("terrain"); }

}  // namespace

TEST(HeightControls, MoveVerticesByTheirBilinearWeight) {
  const Scene s = flat(3);  // nodes at u, v ∈ {0, ½, 1}; the 33 × 33 grid has vertices at k / 32
  const auto ps = height_parameters(s, "terrain");
  ASSERT_EQ(ps.size(), 9u);
  EXPECT_EQ(ps[4].name, "terrain.height.1.1");
  const Mesh& m = s.meshes[terrain(s)];
  SceneState<double> st = lift<double>(s);
  apply_parameter(s, ps[4], 0.2, st);
  const Vec3d up = m.height_controls.up;
  EXPECT_GT(length(up), 0.9);
  for (size_t v = 0; v < m.positions.size(); ++v) {
    const double wu = 1 - std::abs(2 * m.uvs[v].x - 1), wv = 1 - std::abs(2 * m.uvs[v].y - 1);
    EXPECT_LT(length(st.positions[terrain(s)][v] - (m.positions[v] + up * (0.2 * wu * wv))), 1e-12) << v;
  }
  // The centre vertex (u = v = ½) rose by 0.2, a corner not at all, and its normal tilted only where it
  // moved.
  EXPECT_NEAR(dot(st.positions[terrain(s)][16 * 33 + 16] - m.positions[16 * 33 + 16], up) / dot(up, up), 0.2,
              1e-12);
  EXPECT_EQ(length(st.positions[terrain(s)][0] - m.positions[0]), 0.0);
  EXPECT_GT(length(st.normals[terrain(s)][8 * 33 + 8] - m.normals[8 * 33 + 8]), 1e-3);
}

// The forward-mode tangent of a control equals central differences of positions and of the recomputed
// smooth normals: the estimators see the derivative of the scene that fd renders.
TEST(HeightControls, TangentIsTheDerivativeOfPositionsAndNormals) {
  const Scene s = flat(5);
  const Parameter p = find_parameter(s, "terrain.height.1.3");
  const int t = terrain(s);
  Dual theta(0.0);
  theta.v[0] = 1;
  const SceneState<Dual> d = scene_state_at(s, &p, theta);
  const double h = 1e-6;
  const SceneState<double> hi = scene_state_at(s, &p, h), lo = scene_state_at(s, &p, -h);
  double moved = 0;
  for (size_t v = 0; v < s.meshes[t].positions.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      const double fd_p = (hi.positions[t][v][c] - lo.positions[t][v][c]) / (2 * h);
      const double fd_n = (hi.normals[t][v][c] - lo.normals[t][v][c]) / (2 * h);
      EXPECT_NEAR(d.positions[t][v][c].v[0], fd_p, 1e-7);
      EXPECT_NEAR(d.normals[t][v][c].v[0], fd_n, 1e-6);
      EXPECT_NEAR(d.normals[t][v][c].a, s.meshes[t].normals[v][c], 1e-12);  // θ₀ is the scene as loaded
      moved += std::abs(fd_n);
    }
  EXPECT_GT(moved, 1.0);
}

// Refining a stage's controls to the next grid keeps the surface: every vertex where it was.
TEST(HeightControls, RefinedControlsGiveTheSameSurface) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<double> coarse(9);
  for (double& c : coarse) c = u(rng);
  const Scene s3 = flat(3), s9 = flat(9);
  const Scene a = scene_at(s3, height_parameters(s3, "terrain"), coarse);
  const Scene b =
      scene_at(s9, height_parameters(s9, "terrain"), refine_controls(refine_controls(coarse, 3, 5), 5, 9));
  const auto &pa = a.meshes[terrain(a)].positions, &pb = b.meshes[terrain(b)].positions;
  double largest = 0;
  for (size_t v = 0; v < pa.size(); ++v) {
    EXPECT_LT(length(pa[v] - pb[v]), 1e-12) << v;
    largest = std::max(largest, length(pa[v] - s3.meshes[terrain(s3)].positions[v]));
  }
  EXPECT_GT(largest, 0.1);  // the surface did move
  EXPECT_THROW(refine_controls(coarse, 3, 4), std::invalid_argument);
}

TEST(HeightControls, SurfaceErrorIsOneFlatAndZeroAtTheTruth) {
  const Scene truth = load_scene(kScene), s = flat(5);
  EXPECT_NEAR(surface_error(truth, s, s, "terrain"), 1.0, 1e-12);
  EXPECT_NEAR(surface_error(truth, s, truth, "terrain"), 0.0, 1e-12);
  // A heightfield's object must be a heightfield generator, named.
  try {
    flat_heightfield_scene(test::scene_path("fig3_sharp.json"), "object", 5);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("objects.object is not a heightfield"), std::string::npos)
        << e.what();
  }
}

TEST(HeightControls, SceneKeysAreChecked) {
  auto error = [](const std::string& shape) {
    const std::string text = R"({"camera": {"look_at": {"origin": [0, 0, 3], "target": [0, 0, 0]}},
      "materials": {"m": {"type": "diffuse"}},
      "objects": {"t": {"shape": )" +
                             shape + R"(, "material": "m"}},
      "emitters": {"sun": {"type": "vmf_directional", "direction": [0, 0, 1], "irradiance": 1}}})";
    try {
      load_scene_from_text(text, "h.json");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string grid = R"("generator": "heightfield", "resolution": [2, 2], "heights": [0, 0, 0, 0])";
  EXPECT_EQ(error("{" + grid + R"(, "controls": [2, 3]})"), "");
  EXPECT_NE(error("{" + grid + R"(, "controls": [1, 3]})").find("controls"), std::string::npos);
  EXPECT_NE(error("{" + grid + R"(, "controls": [2, 3], "subdivide": 1})").find("controls"),
            std::string::npos);
}

}  // namespace vg
