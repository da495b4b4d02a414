// Edge sampling (issue: edge): edge extraction, the silhouette test, and the primary boundary term against fd
// on a scene whose only discontinuities are seen directly (a cube under a sky and a smooth sun, no floor).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "estimators/edge/edge_set.h"
#include "estimators/edge/edge_tree.h"
#include "estimators/edge/primary_edges.h"
#include "estimators/edge/secondary_edges.h"
#include "estimators/reference_cache.h"
#include "metrics/error_metrics.h"
#include "test_util.h"

namespace vg {

namespace {

Scene scene_with(const std::string& objects, const std::string& emitters = R"("sky": {"type": "constant"})") {
  return load_scene_from_text(
      R"({"camera": {"look_at": {"origin": [0, -4, 1.5], "target": [0, 0, 0], "up": [0, 0, 1]},
    "fov": 30, "size": [32, 32]}, "materials": {"red": {"type": "diffuse", "albedo": [0.8, 0.3, 0.2]}},
    "objects": {)" +
          objects + R"(}, "emitters": {)" + emitters + "}}",
      "edges.json");
}

const char* kCube = R"("object": {"shape": {"generator": "cube"}, "material": "red",
                                  "transform": {"rotate": [25, 15, 35], "scale": 0.6}})";
const char* kSkyAndSun = R"("sky": {"type": "constant", "radiance": 0.3},
    "sun": {"type": "vmf_directional", "direction": [0.3, -0.5, 1], "kappa": 50, "irradiance": 3})";

}  // namespace

TEST(EdgeSet, CubeHasTwelveEdgesAndDropsItsSixDiagonals) {
  EdgeSet set = extract_edges(scene_with(kCube));
  EXPECT_EQ(set.edges.size(), 12u);
  EXPECT_EQ(set.dropped_coplanar, 6u);
  for (const auto& e : set.edges) {
    EXPECT_FALSE(e.boundary);
    EXPECT_NEAR(dot(e.n0, e.n1), 0.0, 1e-9);  // the faces of a cube meet at right angles
  }
}

TEST(EdgeSet, OpenRectangleHasFourBoundaryEdges) {
  EdgeSet set =
      extract_edges(scene_with(R"("object": {"shape": {"generator": "rectangle"}, "material": "red"})"));
  EXPECT_EQ(set.edges.size(), 4u);
  EXPECT_EQ(set.dropped_coplanar, 1u);
  for (const auto& e : set.edges) EXPECT_TRUE(e.boundary);
}

TEST(EdgeSet, SplitVerticesAreWelded) {
  // The cylinder's caps have their own vertices; welded, the rims are creases, not boundaries.
  EdgeSet set = extract_edges(
      scene_with(R"("object": {"shape": {"generator": "cylinder", "segments": 16}, "material": "red"})"));
  size_t boundary = 0;
  for (const auto& e : set.edges) boundary += e.boundary;
  EXPECT_EQ(boundary, 0u);
  EXPECT_EQ(set.edges.size(),
            16u * 3);  // 16 side edges + 2 rims of 16 (cap spokes and side diagonals are flat)
  // The rims split the shading normals (cap up, side outwards): creases, seen as discontinuities from any
  // point in front of a face. The smooth side's edges are discontinuities only as silhouettes.
  size_t creases = 0;
  for (const auto& e : set.edges) creases += e.crease;
  EXPECT_EQ(creases, 32u);
}

TEST(EdgeSet, NonManifoldMeshIsRefusedByName) {
  auto dir = test::fresh_dir("edge-nonmanifold");
  // Three triangles on one edge.
  std::ofstream(dir / "fin.obj")
      << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
  const std::string text = R"({"camera": {"look_at": {"origin": [0, -4, 1], "target": [0, 0, 0]}},
    "materials": {"m": {"type": "diffuse"}}, "objects": {"fin": {"shape": {"mesh": "fin.obj"}, "material": "m"}},
    "emitters": {"sky": {"type": "constant"}}})";
  try {
    Scene s = load_scene_from_text(text, (dir / "scene.json").string());
    extract_edges(s);
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("fin"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(EdgeSet, SilhouetteTest) {
  MeshEdge e;
  e.n0 = {0, 0, 1};
  e.n1 = {1, 0, 0};  // the edge of a box along y, faces up and towards +x
  const Vec3d v0(0, 0, 0);
  EXPECT_FALSE(is_silhouette(e, v0, {1, 0, 1}));  // both faces towards p
  EXPECT_TRUE(is_silhouette(e, v0, {-1, 0, 1}));  // top towards p, side away
  EXPECT_TRUE(is_silhouette(e, v0, {1, 0, -1}));
  EXPECT_FALSE(is_silhouette(e, v0, {-1, 0, -1}));   // both away
  EXPECT_FALSE(is_discontinuity(e, v0, {1, 0, 1}));  // one shading normal across: no jump
  e.crease = true;
  EXPECT_TRUE(is_discontinuity(e, v0, {1, 0, 1}));     // a crease seen from the front jumps
  EXPECT_FALSE(is_discontinuity(e, v0, {-1, 0, -1}));  // ...but not from behind both faces
  MeshEdge b;
  b.boundary = true;
  b.n0 = {0, 0, 1};
  EXPECT_TRUE(is_silhouette(b, v0, {0, 0, -5}));
}

TEST(EdgeSampling, PrimaryTermMatchesFdWhereNaiveFails) {
  Scene scene = scene_with(kCube, kSkyAndSun);
  for (const char* name : {"object.translate.x", "object.scale"}) {
    const Parameter p = find_parameter(scene, name);
    const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
    const double edge = mae_rel(test::estimate(scene, "edge", &p, 64, 1).gradient(), ref);
    const double naive = mae_rel(test::estimate(scene, "naive", &p, 64, 1).gradient(), ref);
    std::printf("[ measured ] cube under sky %s at 64 spp: naive MAE_rel %.4f, edge %.4f\n", name, naive,
                edge);
    EXPECT_LT(edge, 0.03);  // measured 0.0125 (translate.x), 0.0108 (scale)
    EXPECT_GT(naive, 0.1);  // measured 0.127
  }
}

// Unbiased: more edge samples bring the error against a high-spp reference down.
TEST(EdgeSampling, ErrorFallsWithMoreSamples) {
  Scene scene = scene_with(kCube, kSkyAndSun);
  const Parameter p = find_parameter(scene, "object.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
  EstimateRequest req;
  req.scene = &scene;
  req.params = {p};
  req.spp = 64;
  double err[2];
  for (int i = 0; i < 2; ++i) {
    req.options.edge.primary_spp = i == 0 ? 4 : 16;
    err[i] = mae_rel(run_estimator(find_estimator("edge"), req).gradient(), ref);
  }
  std::printf("[ measured ] primary edge samples 4 -> 16 per pixel: MAE_rel %.4f -> %.4f\n", err[0], err[1]);
  EXPECT_LT(err[1], 0.75 * err[0]);
}

// Secondary edges: the shadow-only scene, whose gradient is all secondary boundary term.
TEST(EdgeSampling, ShadowOnlySceneMatchesFd) {
  Scene scene = test::small_scene("shadow.json", 32);
  const Parameter p = find_parameter(scene, "occluder.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
  const double edge = mae_rel(test::estimate(scene, "edge", &p, 2048, 1).gradient(), ref);
  const double naive = mae_rel(test::estimate(scene, "naive", &p, 256, 1).gradient(), ref);
  std::printf("[ measured ] shadow.json occluder.translate.x: edge (2048 spp) MAE_rel %.4f, naive %.4f\n",
              edge, naive);
  EXPECT_LT(edge, 0.05);  // measured 0.0508 at 1024 spp with the hierarchy, 0.0385 with the linear scan
  EXPECT_GT(naive, 0.3);
}

TEST(EdgeSampling, SharpObjectAndShadowSceneMatchFd) {
  for (const char* name : {"fig3_sharp.json", "fig3_shadow.json"}) {
    Scene scene = test::small_scene(name, 32);
    const Parameter p = find_parameter(scene, "object.translate.x");
    const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
    const double edge = mae_rel(test::estimate(scene, "edge", &p, 128, 1).gradient(), ref);
    const double naive = mae_rel(test::estimate(scene, "naive", &p, 128, 1).gradient(), ref);
    // MAE_rel divides by max |ref|, so an all-zero gradient already scores mean|ref|/max|ref| over the mask
    // (0.091 and 0.088 here): that, not 0.3, is what "misses the boundary term entirely" means on these
    // scenes.
    const double zero = mae_rel(Image(ref.width(), ref.height()), ref);
    std::printf(
        "[ measured ] %s object.translate.x at 128 spp: edge MAE_rel %.4f, naive %.4f, zero image %.4f\n",
        name, edge, naive, zero);
    EXPECT_LT(edge, 0.05);         // measured 0.017 (sharp), 0.031 (shadow)
    EXPECT_LT(edge, 0.5 * zero);   // edge recovers at least half of it (measured 0.18x, 0.38x)...
    EXPECT_GT(naive, 0.8 * zero);  // ...naive next to none of it (measured 0.088 vs 0.091, 0.080 vs 0.088)
  }
}

// A capped cylinder moving along its axis: its sides do not move in the image, but the cap's rim — split
// shading normals between a lit cap and a dark side, both visible — does. Edges that are creases only in the
// shading normals must be sampled too (fig11 measured edge's bias at 0.055 before they were).
TEST(EdgeSampling, SplitNormalCreaseOfACylinderMatchesFd) {
  Scene scene = test::small_scene("fig11_cylinder.json", 32);
  const Parameter p = find_parameter(scene, "object.translate.z");
  const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
  const double edge = mae_rel(test::estimate(scene, "edge", &p, 128, 1).gradient(), ref);
  const double naive = mae_rel(test::estimate(scene, "naive", &p, 128, 1).gradient(), ref);
  std::printf("[ measured ] fig11_cylinder object.translate.z at 128 spp: edge MAE_rel %.4f, naive %.4f\n",
              edge, naive);
  EXPECT_LT(edge, 0.04);
  EXPECT_LT(edge, 0.5 * naive);
}

// A coarse smooth-shaded sphere (320 triangles) against the sky: its interpolated normals turn away from the
// viewer in a thin band inside the silhouette, which a wo-dependent diffuse BSDF rendered black, a
// discontinuity on no mesh edge: edge read 1.32× fd's gradient here (1.19–1.43 at 5120 triangles). With a
// diffuse BSDF that does not look at wo (bsdf.h) edge matches fd; naive recovers nothing.
TEST(EdgeSampling, CoarseSmoothSphereAgainstTheSkyMatchesFd) {
  const Scene scene = scene_with(R"("object": {"shape": {"generator": "sphere", "subdivisions": 2},
                                               "material": "red", "transform": {"scale": 0.6}})",
                                 R"("sky": {"type": "constant", "radiance": 1})");
  const Parameter p = find_parameter(scene, "object.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 8192, 0.02);
  const double edge = projection(test::estimate(scene, "edge", &p, 256, 1).gradient(), ref);
  const double naive = projection(test::estimate(scene, "naive", &p, 256, 1).gradient(), ref);
  std::printf(
      "[ measured ] coarse sphere against the sky, translate.x: projection on fd edge %.4f, naive %.4f\n",
      edge, naive);
  EXPECT_NEAR(edge, 1.0, 0.05);
  EXPECT_LT(std::abs(naive), 0.1);
}

// Unbiased: four times the secondary samples bring the error against the reference down (variance halves).
TEST(EdgeSampling, SecondaryErrorFallsWithMoreSamples) {
  Scene scene = test::small_scene("shadow.json", 32);
  const Parameter p = find_parameter(scene, "occluder.translate.x");
  const Image ref = test::fd_reference_image(scene, p, 16384, 0.03);
  const double few = mae_rel(test::estimate(scene, "edge", &p, 64, 2).gradient(), ref);
  const double many = mae_rel(test::estimate(scene, "edge", &p, 256, 2).gradient(), ref);
  std::printf("[ measured ] shadow.json secondary edges 64 -> 256 spp: MAE_rel %.4f -> %.4f\n", few, many);
  EXPECT_LT(many, 0.7 * few);
}

TEST(EdgeSampling, BitwiseIdenticalForOneAndTwoThreads) {
  Scene scene = scene_with(kCube, kSkyAndSun);
  const Parameter p = find_parameter(scene, "object.rotate.z");
  Estimate one = test::estimate(scene, "edge", &p, 2, 5, 1), two = test::estimate(scene, "edge", &p, 2, 5, 2);
  ASSERT_EQ(one.gradient().values().size(), two.gradient().values().size());
  EXPECT_EQ(std::memcmp(one.gradient().values().data(), two.gradient().values().data(),
                        one.gradient().values().size() * sizeof(double)),
            0);
}

TEST(EdgeSampling, NoNonFiniteValuesOnShippedScenes) { test::expect_finite_on_shipped_scenes("edge"); }

// A primary edge sample on an edge that does not move adds (L_A − L_B) · 0: its side paths are not traced.
// A floor whose far border is in view, a cube behind the camera: moving the cube, the primary pass traces
// nothing (edge without secondary edges traces the rays of naive, its interior term, and no more); moving
// the floor, it traces the border's side paths.
TEST(EdgeSampling, PrimaryPassTracesNoPathsForEdgesThatDoNotMove) {
  Scene scene = scene_with(std::string(R"("floor": {"shape": {"generator": "rectangle"}, "material": "red",
                                                      "transform": {"translate": [0, 0, -0.5], "scale": 4}},
                                           )") +
                           R"("object": {"shape": {"generator": "cube"}, "material": "red",
                                       "transform": {"translate": [0, -6, 1.5], "scale": 0.3}})");
  EstimateRequest req;
  req.scene = &scene;
  req.spp = 4;
  req.options.edge.secondary = false;
  uint64_t primary_rays[2];
  for (int moving_floor = 0; moving_floor < 2; ++moving_floor) {
    req.params = {find_parameter(scene, moving_floor ? "floor.translate.z" : "object.translate.x")};
    const uint64_t edge = run_estimator(find_estimator("edge"), req).rays;
    const uint64_t naive = run_estimator(find_estimator("naive"), req).rays;
    primary_rays[moving_floor] = edge - naive;
  }
  std::printf("[ measured ] primary-pass rays, still floor border: %llu, moving: %llu\n",
              (unsigned long long)primary_rays[0], (unsigned long long)primary_rays[1]);
  EXPECT_EQ(primary_rays[0], 0u);
  EXPECT_GT(primary_rays[1], uint64_t(scene.camera.width) * scene.camera.height * req.spp);
}

}  // namespace vg

namespace vg {

// The hierarchy's pdf is exact, with and without the cosine weighting of diffuse surfaces: sampled
// frequencies match pdf(), its mass lies on discontinuity edges only, and Σ pdf + P(no edge) = 1.
TEST(EdgeTree, SampledFrequenciesMatchThePdf) {
  Scene scene = test::small_scene("shadow.json", 8);
  const EdgeSet set = extract_edges(scene);
  const EdgeTree tree(scene, set);
  const Vec3d up(0, 0, 1);
  for (const bool cosine : {false, true})
    for (const Vec3d x : {Vec3d(1.3, -0.5, 0), Vec3d(0.3, 0.2, 0)}) {
      std::vector<double> pdf(set.edges.size());
      double mass = 0;
      for (size_t e = 0; e < set.edges.size(); ++e) {
        pdf[e] = tree.pdf(x, &up, int(e), cosine);
        mass += pdf[e];
        if (pdf[e] > 0) {
          const MeshEdge& me = set.edges[e];
          EXPECT_TRUE(is_discontinuity(me, scene.meshes[me.mesh].positions[me.v0], x));
        }
      }
      EXPECT_GT(mass, 0.01);
      EXPECT_LE(mass, 1 + 1e-12);
      const int n = 400000;
      std::vector<int> count(set.edges.size(), 0);
      int failed = 0;
      for (int i = 0; i < n; ++i) {
        const EdgeTree::Pick p = tree.sample(x, &up, (i + 0.5) / n, cosine);
        if (p.edge < 0) {
          ++failed;
          continue;
        }
        ++count[p.edge];
        ASSERT_NEAR(p.pdf, pdf[p.edge], 1e-12 * (1 + pdf[p.edge]));
      }
      // χ² over edges with an expected count of at least 5 (the rest pooled).
      double chi2 = 0, pooled_expected = 0, pooled_observed = 0;
      int dof = 0;
      for (size_t e = 0; e < set.edges.size(); ++e) {
        const double expected = pdf[e] * n;
        if (expected >= 5) {
          chi2 += (count[e] - expected) * (count[e] - expected) / expected;
          ++dof;
        } else {
          pooled_expected += expected, pooled_observed += count[e];
        }
      }
      EXPECT_NEAR(double(failed) / n, 1 - mass, 5e-3);
      EXPECT_LT(chi2, dof + 5 * std::sqrt(2.0 * dof));  // stratified u: far below this in practice
      EXPECT_NEAR(pooled_observed, pooled_expected, 5 * std::sqrt(pooled_expected + 1));
    }
}

// Efficiency of the hierarchy on a finely tessellated occluder (shadow.json with a 15,870-edge geodesic
// sphere): most descents must reach a discontinuity edge, and the variance of its edge choice relative to
// the exact arc-length scan, Σ p_scan² / p_tree, must stay small. (Before the bounds were tightened, 0.7 %
// of descents reached one and the factor was about 250.)
TEST(EdgeTree, DescentsReachDiscontinuitiesOnAFineSphere) {
  std::ifstream in(test::scene_path("shadow.json"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string coarse = R"("subdivisions": 3)";
  text.replace(text.find(coarse), coarse.size(), R"("frequency": 23)");
  const Scene scene = load_scene_from_text(text, test::scene_path("shadow.json"));
  const EdgeSet set = extract_edges(scene);
  ASSERT_EQ(set.edges.size(), 30u * 23 * 23 + 8);
  const EdgeTree tree(scene, set);
  const Vec3d up(0, 0, 1);
  for (const Vec3d x : {Vec3d(1.3, -0.5, 0), Vec3d(0.3, 0.2, 0)}) {
    EdgeArcs arcs;
    arcs.build(scene, set, x, &up);
    double mass = 0, variance_factor = 0;
    for (size_t k = 0; k < arcs.edge.size(); ++k) {
      const double p_tree = tree.pdf(x, &up, arcs.edge[k]);
      const double p_scan = k == 0 ? arcs.cdf[0] : arcs.cdf[k] - arcs.cdf[k - 1];
      ASSERT_GT(p_tree, 0) << "a discontinuity edge the hierarchy can never pick";
      mass += p_tree;
      variance_factor += p_scan * p_scan / p_tree;
    }
    std::printf("[ measured ] x = (%.1f, %.1f): descent mass on discontinuities %.3f, variance factor %.2f\n",
                x.x, x.y, mass, variance_factor);
    EXPECT_GT(mass, 0.5);             // measured 0.71, 0.64
    EXPECT_LT(variance_factor, 5.0);  // measured 1.96, 3.20
  }
}

}  // namespace vg
