// Shapes of the geometric-complexity experiment (paper Fig. 10): teapot, Loop subdivision, displacement,
// tree, and the loader keys that make them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "core/atomic_file.h"
#include "estimators/edge/edge_set.h"
#include "scene/displace.h"
#include "scene/json_reader.h"
#include "scene/subdivide.h"
#include "scene/teapot.h"
#include "scene/tree_shape.h"
#include "test_util.h"

namespace vg {

namespace {

struct Box {
  Vec3d lo{1e300}, hi{-1e300};
};
Box bounds(const std::vector<Vec3d>& points) {
  Box b;
  for (const Vec3d& p : points)
    for (int c = 0; c < 3; ++c) b.lo[c] = std::min(b.lo[c], p[c]), b.hi[c] = std::max(b.hi[c], p[c]);
  return b;
}

// Directed edge -> uses, over all triangles.
std::map<std::pair<uint32_t, uint32_t>, int> directed_edges(const ShapeData& s) {
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k) ++uses[{t[k], t[(k + 1) % 3]}];
  return uses;
}

// The edges the edge estimator works with, for a mesh on its own.
EdgeSet edges_of(const ShapeData& s) {
  Scene scene;
  Mesh m;
  m.name = "shape";
  m.positions = s.positions;
  m.normals = s.normals;
  m.triangles = s.triangles;
  scene.meshes.push_back(m);
  return extract_edges(scene);
}

uint32_t nearest_vertex(const ShapeData& s, const Vec3d& p) {
  uint32_t best = 0;
  for (uint32_t i = 0; i < s.positions.size(); ++i)
    if (length(s.positions[i] - p) < length(s.positions[best] - p)) best = i;
  return best;
}

}  // namespace

TEST(ShapesTeapot, EmbeddedDataIsTheRepositoryFile) {
  EXPECT_EQ(std::string(teapot_patch_text()),
            read_text_file(std::string(VISGRAD_SOURCE_DIR) + "/data/utah-teapot-patches.txt"));
  EXPECT_EQ(parse_bezier_patches(teapot_patch_text()).size(), 32u);
  EXPECT_THROW(parse_bezier_patches("patches 1\npatch\n1 2 3\n"), std::runtime_error);  // 1 point, not 16
}

TEST(ShapesTeapot, BoundingBoxIsTheNewellTeapots) {
  // A Bézier patch lies in the convex hull of its control points and passes through its corner points, so
  // where the extreme control point is a corner the extent is exact: the lid knob's top (0, 0, 3.15), the
  // bottom's pole (0, 0, 0), the body's widest points (0, ±2, 0.9) and the handle's back (−3, 0, 1.8).
  // The spout's lip bulges between its corner (3.3, 0, 2.4) and the hull bound 3.525.
  const Box hull = bounds([] {
    std::vector<Vec3d> all;
    for (const auto& p : parse_bezier_patches(teapot_patch_text())) all.insert(all.end(), p.begin(), p.end());
    return all;
  }());
  EXPECT_EQ(hull.hi.z, 3.15);
  EXPECT_EQ(hull.lo.z, 0.0);
  EXPECT_EQ(hull.lo.x, -3.0);
  EXPECT_EQ(hull.hi.x, 3.525);
  for (int n : {2, 8}) {
    const Box b = bounds(make_teapot(n).positions);
    EXPECT_NEAR(b.hi.z, 3.15, 1e-12);
    EXPECT_NEAR(b.lo.z, 0.0, 1e-12);
    EXPECT_NEAR(b.lo.x, -3.0, 1e-12);
    EXPECT_NEAR(b.lo.y, -2.0, 1e-12);
    EXPECT_NEAR(b.hi.y, 2.0, 1e-12);
    EXPECT_GE(b.hi.x, 3.3);
    EXPECT_LE(b.hi.x, 3.525);
  }
}

TEST(ShapesTeapot, WeldedWithTheExpectedTopology) {
  for (int n : {2, 3, 8}) {
    const ShapeData s = make_teapot(n);
    // 32 patches × 2n² triangles, less the n that collapse along the pole of each of the 4 lid-top and 4
    // bottom patches.
    EXPECT_EQ(s.triangles.size(), size_t(64 * n * n - 8 * n)) << n;
    // Boundary edges: this data has a bottom (patches 28–31 close the body at (0, 0, 0)), but the lid is a
    // shell of its own whose rim (radius 1.3) rests inside the body's rim (radius 1.4), and the handle and
    // spout are open tubes. Six loops: body rim 4 patch sides, lid rim 4, the handle's and the spout's two
    // ends 2 each: 16 patch sides of n edges. Anything not welded would add boundary edges.
    size_t boundary = 0, unmatched_twice = 0;
    const auto uses = directed_edges(s);
    for (const auto& [e, k] : uses) {
      unmatched_twice += k > 1;  // the same direction twice: non-manifold or flipped
      boundary += !uses.count({e.second, e.first});
    }
    EXPECT_EQ(boundary, size_t(16 * n)) << n;
    EXPECT_EQ(unmatched_twice, 0u) << n;
    // Euler: shells body (a disk), lid (a disk), handle and spout (annuli) give V − E + F = 1 + 1 + 0 + 0.
    const size_t edges = (3 * s.triangles.size() + boundary) / 2;
    EXPECT_EQ(s.positions.size(), 2 + edges - s.triangles.size()) << n;
    EXPECT_EQ(s.positions.size(), size_t(32 * n * n + 4 * n + 2)) << n;
    const double size = length(bounds(s.positions).hi - bounds(s.positions).lo);
    double min_area = 1e300;
    for (const auto& t : s.triangles)
      min_area = std::min(min_area, length(cross(s.positions[t[1]] - s.positions[t[0]],
                                                 s.positions[t[2]] - s.positions[t[0]])));
    EXPECT_GT(min_area, 1e-6 * size * size) << n;
    // The edge estimator's own welding (by exact position) must find the same manifold: the handle's end
    // touches the body at (−2, 0, 0.9) only, so that vertex was split (and moved 1e-7 into the body).
    size_t extracted_boundary = 0;
    for (const MeshEdge& e : edges_of(s).edges) extracted_boundary += e.boundary;
    EXPECT_EQ(extracted_boundary, size_t(16 * n)) << n;
  }
  EXPECT_THROW(make_teapot(1), std::runtime_error);  // tubes of 2-vertex cross-sections: not manifold
}

TEST(ShapesTeapot, FacesOutwards) {
  for (int n : {2, 8}) {
    const ShapeData s = make_teapot(n);
    auto normal_at = [&](const Vec3d& p) { return s.normals[nearest_vertex(s, p)]; };
    EXPECT_GT(normal_at({0, 0, 3.15}).z, 0.99) << n;                  // lid knob top
    EXPECT_LT(normal_at({0, 0, 0}).z, -0.99) << n;                    // bottom
    EXPECT_LT(normal_at({0, -2, 0.9}).y, -0.9) << n;                  // body, widest
    EXPECT_LT(normal_at({-3, 0, 1.8}).x, -0.5) << n;                  // handle, outermost
    EXPECT_LT(normal_at({2.5375, -0.34125, 1.621875}).y, -0.5) << n;  // spout, side
    // Winding agrees with the smooth normals everywhere, once the mesh resolves the rim's lip (at n = 2 one
    // triangle spans its fold, and its vertex normals average across it).
    if (n < 8) continue;
    for (const auto& t : s.triangles) {
      const Vec3d g = cross(s.positions[t[1]] - s.positions[t[0]], s.positions[t[2]] - s.positions[t[0]]);
      ASSERT_GT(dot(g, s.normals[t[0]] + s.normals[t[1]] + s.normals[t[2]]), 0) << n;
    }
  }
}

TEST(ShapesSubdivide, FourTimesTheTrianglesAndVerticesMoveSlightly) {
  const ShapeData ico = make_icosphere(1);
  for (int k : {1, 2}) {
    const ShapeData s = loop_subdivide(ico, k);
    EXPECT_EQ(s.triangles.size(), ico.triangles.size() << (2 * k));
    EXPECT_EQ(s.normals.size(), s.positions.size());
    // Loop points are convex combinations of the control mesh, which is inscribed in the unit sphere: they
    // stay inside it, and the limit surface of an 80-triangle icosphere is within 10 % of the sphere.
    for (const Vec3d& p : s.positions) {
      EXPECT_LE(length(p), 1 + 1e-12);
      EXPECT_GT(length(p), 0.9);
    }
  }
  // Teapot: OpenMesh keeps the old vertices first; each moves towards the limit surface by much less than
  // the mesh's longest edge, and the box shrinks by under 1 % of the size.
  const ShapeData t = make_teapot(6), ts = loop_subdivide(t, 2);
  EXPECT_EQ(ts.triangles.size(), 16 * t.triangles.size());
  double longest = 0, moved = 0;
  for (const auto& [e, k] : directed_edges(t))
    longest = std::max(longest, length(t.positions[e.first] - t.positions[e.second]));
  for (size_t i = 0; i < t.positions.size(); ++i)
    moved = std::max(moved, length(ts.positions[i] - t.positions[i]));
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, 0.25 * longest);  // 0.061 against 0.64 here
  const Box a = bounds(t.positions), b = bounds(ts.positions);
  for (int c = 0; c < 3; ++c) {
    EXPECT_GE(b.lo[c], a.lo[c] - 1e-12);
    EXPECT_LE(b.hi[c], a.hi[c] + 1e-12);
    EXPECT_LT((a.hi[c] - a.lo[c]) - (b.hi[c] - b.lo[c]), 0.01 * length(a.hi - a.lo));
  }
  // Three triangles on one edge: refused by name, not subdivided into garbage.
  ShapeData fan;
  fan.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  fan.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_THROW(loop_subdivide(fan, 1), std::runtime_error);
}

TEST(ShapesDisplace, DeterministicBoundedAlongTheNormalAndSeeded) {
  const ShapeData sphere = make_icosphere(3);  // unit sphere, normals = positions
  const double a = 0.01;
  const ShapeData d1 = displace_along_normals(sphere, a, 1), again = displace_along_normals(sphere, a, 1),
                  d2 = displace_along_normals(sphere, a, 2);
  double largest = 0, mean = 0;
  size_t differ = 0;
  for (size_t i = 0; i < sphere.positions.size(); ++i) {
    EXPECT_EQ(d1.positions[i].x, again.positions[i].x);
    EXPECT_EQ(d1.positions[i].z, again.positions[i].z);
    const Vec3d step = d1.positions[i] - sphere.positions[i];
    EXPECT_LE(length(step), a * (1 + 1e-12));
    EXPECT_LT(length(cross(step, sphere.normals[i])), 1e-15);  // along the normal
    largest = std::max(largest, length(step));
    mean += dot(step, sphere.normals[i]) / a / double(sphere.positions.size());
    differ += length(d2.positions[i] - d1.positions[i]) > 1e-6;
  }
  EXPECT_GT(largest, 0.95 * a);    // 642 vertices: P(all |u| < 0.95) = 0.95^642 ≈ 5e-15
  EXPECT_LT(std::abs(mean), 0.1);  // u is centred: mean of 642 has a standard deviation of 0.023
  EXPECT_GT(differ, sphere.positions.size() * 9 / 10);
  // Split seams (the capped cylinder's rims) move as one: no crack opens.
  const ShapeData cyl = make_cylinder(12, true), dc = displace_along_normals(cyl, 0.05, 3);
  for (size_t i = 0; i < cyl.positions.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      if (length(cyl.positions[i] - cyl.positions[j]) == 0) {
        EXPECT_EQ(length(dc.positions[i] - dc.positions[j]), 0.0);
      }
    }
  for (double bad : {-0.1, 1.0, std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(displace_along_normals(sphere, bad, 0), std::invalid_argument);
}

TEST(ShapesTree, CountsAndDeterminism) {
  const int leaves = 1000;
  const ShapeData t = make_tree(leaves, 3);
  const size_t tube = 2 * kTreeSegments * kTreeBranches;
  EXPECT_EQ(t.triangles.size(), tube + 2 * leaves);
  EXPECT_EQ(t.positions.size(), tube + 4 * leaves);
  EXPECT_EQ(t.normals.size(), t.positions.size());
  // Edges the estimator keeps: per tube kTreeSegments sides and 2 kTreeSegments rim edges (the diagonals of
  // its planar side quads are dropped as coplanar), per leaf its 4 border edges (the diagonal likewise).
  // 85 · 18 + 4 N, e.g. 5.0M edges at N = 1.25M.
  const EdgeSet e = edges_of(t);
  size_t boundary = 0;
  for (const MeshEdge& m : e.edges) boundary += m.boundary;
  EXPECT_EQ(e.edges.size(), size_t(3 * kTreeSegments * kTreeBranches + 4 * leaves));
  EXPECT_EQ(boundary, size_t(2 * kTreeSegments * kTreeBranches + 4 * leaves));
  EXPECT_EQ(e.dropped_coplanar, size_t(kTreeSegments * kTreeBranches + leaves));
  // A pure function of (leaves, seed), and leaf k does not depend on how many leaves there are.
  const ShapeData same = make_tree(leaves, 3), other = make_tree(leaves, 4), fewer = make_tree(10, 3);
  for (size_t i = 0; i < t.positions.size(); ++i) ASSERT_EQ(length(t.positions[i] - same.positions[i]), 0.0);
  for (size_t i = 0; i < fewer.positions.size(); ++i)
    ASSERT_EQ(length(t.positions[i] - fewer.positions[i]), 0.0);
  EXPECT_GT(length(t.positions.back() - other.positions.back()), 1e-3);
  const Box b = bounds(t.positions);
  EXPECT_GT(b.lo.z, -0.3);  // leaves may hang a little below branches, not below the ground by much
  EXPECT_GT(b.hi.z, 1.5);
  EXPECT_LT(b.hi.z, 2.6);
}


TEST(Shapes, GeneratorsHaveTheExpectedTopology) {
  ShapeData cube = make_cube();
  EXPECT_EQ(cube.positions.size(), 8u);
  EXPECT_EQ(cube.triangles.size(), 12u);
  EXPECT_TRUE(cube.normals.empty());  // flat shading
  EXPECT_EQ(make_icosphere(2).triangles.size(), 320u);
  EXPECT_EQ(make_icosphere(2).positions.size(), 162u);  // 10 · 4^s + 2
  // Geodesic sphere of frequency f: 20 f² triangles and 10 f² + 2 vertices, i.e. every vertex on the
  // icosahedron's edges shared by its two faces (30 f² edges by Euler's formula).
  EXPECT_EQ(make_geodesic_sphere(7).triangles.size(), 980u);
  EXPECT_EQ(make_geodesic_sphere(7).positions.size(), 492u);
  for (const Vec3d& p : make_geodesic_sphere(5).positions) EXPECT_NEAR(length(p), 1.0, 1e-12);
  EXPECT_EQ(make_cylinder(16, true).triangles.size(), 64u);
  EXPECT_EQ(make_disk(8, 2).triangles.size(), 8u + 16u);
  EXPECT_EQ(make_heightfield(3, 4, std::vector<double>(12, 0.0)).triangles.size(), 12u);
}

TEST(Shapes, ClosedShapesFaceOutwards) {
  // Σ over triangles of (centroid · area-normal) = 3 × volume > 0 for outward-facing closed meshes.
  for (const ShapeData& s :
       {make_cube(), make_icosphere(2), make_geodesic_sphere(3), make_cylinder(24, true)}) {
    double v = 0;
    for (const auto& t : s.triangles) {
      Vec3d a = s.positions[t[0]], b = s.positions[t[1]], c = s.positions[t[2]];
      v += dot((a + b + c) / 3.0, cross(b - a, c - a)) / 6.0;
    }
    EXPECT_GT(v, 0.5);
  }
}


}  // namespace vg

namespace vg {

// The uv sphere duplicates its seam and pole vertices (a texture needs continuous uvs on every triangle); the
// duplicates must sit at exactly one position, or the edge estimator sees the seam and the poles as open
// boundaries (silhouettes from everywhere) and a displacement tears them open.
TEST(ShapesUvSphere, SeamAndPolesAreClosedAndUvsContinuous) {
  const ShapeData s = make_uv_sphere(16, 8);
  EXPECT_EQ(s.positions.size(), size_t(17 * 9));
  EXPECT_EQ(s.triangles.size(), size_t(16 * (2 * 8 - 2)));
  size_t boundary = 0;
  for (const MeshEdge& e : edges_of(s).edges) boundary += e.boundary;
  EXPECT_EQ(boundary, 0u);
  for (const auto& t : s.triangles) {
    double umin = 1, umax = 0;
    for (uint32_t v : t) umin = std::min(umin, s.uvs[v].x), umax = std::max(umax, s.uvs[v].x);
    EXPECT_LE(umax - umin, 1.0 / 16 + 1e-12);  // no triangle spans the seam in uv
    const Vec3d n = cross(s.positions[t[1]] - s.positions[t[0]], s.positions[t[2]] - s.positions[t[0]]);
    EXPECT_GT(dot(n, s.positions[t[0]] + s.positions[t[1]] + s.positions[t[2]]), 0);  // outward
  }
}

TEST(ShapesUvSphere, ATextureNeedsTheShapesUvs) {
  const std::string base =
      R"({"camera": {"look_at": {"origin": [0, 0, 5], "target": [0, 0, 0]}, "size": [4, 4]},
      "emitters": {"sky": {"type": "constant", "radiance": 1}}, "materials": {"t": {"type": "diffuse", "albedo":
      {"texture": {"resolution": [2, 2], "value": 0.5}}}}, "objects": {"o": {"shape": {"generator": "SHAPE"},
      "material": "t"}}})";
  auto with = [&](const std::string& shape) {
    std::string text = base;
    text.replace(text.find("SHAPE"), 5, shape);
    return text;
  };
  EXPECT_NO_THROW(load_scene_from_text(with("uv_sphere"), "t.json"));
  try {
    load_scene_from_text(with("sphere"), "t.json");
    FAIL() << "a texture on the icosphere (no uvs) was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("has an albedo texture, but this shape has no uvs"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace vg
