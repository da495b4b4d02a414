#include <gtest/gtest.h>

#include <cmath>

#include "scene/json_reader.h"
#include "scene/shapes.h"
#include "test_util.h"

namespace vg {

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

TEST(SceneLoader, LoadsTheDefaultScene) {
  Scene s = load_scene(test::scene_path("shadow.json"));
  EXPECT_EQ(s.meshes.size(), 3u);
  EXPECT_GE(s.find_mesh("occluder"), 0);
  EXPECT_EQ(s.camera.width, 64);
  ASSERT_EQ(s.emitters.size(), 1u);
  EXPECT_EQ(s.emitters[0].type, EmitterType::kSmoothArea);
  EXPECT_EQ(s.emitters[0].falloff, Falloff::kSquare);
  EXPECT_NEAR(s.emitters[0].total_area, 4 * 0.8 * 0.8, 1e-9);
  const Mesh& occ = s.meshes[s.find_mesh("occluder")];
  EXPECT_NEAR(occ.centre.z, 1.6, 1e-9);
  EXPECT_FALSE(occ.normals.empty());  // the sphere is smooth-shaded
}

TEST(SceneLoader, AllShippedScenesLoad) {
  for (const char* name : {"shadow.json", "fig3_sharp.json", "fig3_smooth.json", "fig3_shadow.json",
                           "fig3_glossy.json", "fig3_dielectric.json"}) {
    Scene s = load_scene(test::scene_path(name));
    if (std::string(name) != "shadow.json") {
      EXPECT_GE(s.find_mesh("object"), 0) << name;
    }
  }
}

namespace {
std::string error_of(const std::string& text) {
  try {
    load_scene_from_text(text, "bad.json");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
const std::string kHead = R"({"camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}},
  "materials": {"m": {"type": "diffuse"}}, "objects": {)";
const std::string kLight = R"("l": {"shape": {"generator": "rectangle"}, "emitter": {"type": "area"}})";
}  // namespace

TEST(SceneLoader, ErrorsNameFileAndKey) {
  EXPECT_NE(error_of("{ nope").find("bad.json: malformed JSON"), std::string::npos);
  EXPECT_NE(
      error_of(
          kHead +
          R"("o": {"shape": {"generator": "cube"}, "material": "m", "transform": {"rotat": [1, 2, 3]}}, )" +
          kLight + "}}")
          .find("bad.json: objects.o.transform.rotat: unknown key"),
      std::string::npos);
  EXPECT_NE(error_of(kHead + R"("o": {"shape": {"generator": "cube"}, "material": "nope"}, )" + kLight + "}}")
                .find("objects.o.material: unknown material 'nope'"),
            std::string::npos);
  EXPECT_NE(
      error_of(kHead + R"("o": {"shape": {"generator": "sphere", "subdivisions": 40}, "material": "m"}, )" +
               kLight + "}}")
          .find("objects.o.shape.subdivisions: must be between 0 and 9"),
      std::string::npos);
  EXPECT_NE(error_of(kHead + R"("o": {"shape": {"mesh": "missing.obj"}, "material": "m"}, )" + kLight + "}}")
                .find("mesh file not found"),
            std::string::npos);
  EXPECT_NE(
      error_of(kHead + R"("o": {"shape": {"generator": "cube"}, "material": "m"}}})").find("no emitter"),
      std::string::npos);
  EXPECT_NE(
      error_of(kHead +
               R"("o": {"shape": {"generator": "cube"}, "material": "m", "transform": {"scale": "big"}}, )" +
               kLight + "}}")
          .find("objects.o.transform.scale: expected an array of 3 numbers"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          kHead +
          R"("o": {"shape": {"generator": "cube"}, "material": "m"}, "l": {"shape": {"generator": "cube"}, "emitter": {"type": "smooth_area"}}}})")
          .find("smooth_area needs a rectangle or disk"),
      std::string::npos);
}

TEST(SceneLoader, CoordinatesBeyondTheTraceableBoundAreRefused) {
  // Camera points of 1e19 and more aborted the process inside Embree (its ray.valid() assertion). Every
  // coordinate the renderer traces is refused beyond kMaxCoordinate, with the key and the bound named.
  const std::string head = R"({"materials": {"m": {"type": "diffuse"}}, )";
  const std::string light = R"("l": {"shape": {"generator": "rectangle"}, "emitter": {"type": "area"}})";
  const std::string camera = R"("camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}}, )";
  auto scene_with = [&](const std::string& cam, const std::string& object, const std::string& emitters = "") {
    return head + cam + R"("objects": {"o": )" + object + ", " + light + "}" + emitters + "}";
  };
  const std::string cube = R"({"shape": {"generator": "cube"}, "material": "m"})";
  const struct {
    std::string text, message;
  } cases[] = {
      {scene_with(
           R"("camera": {"look_at": {"origin": [-9223372036854775808, -4.2, 3], "target": [0, 0, 0]}}, )",
           cube),
       "camera.look_at.origin: -9.22337e+18 is beyond ±1e11"},
      {scene_with(R"("camera": {"look_at": {"origin": [0, -3, 1], "target": [1e308, 0, 0]}}, )", cube),
       "camera.look_at.target: 1e+308 is beyond ±1e11"},
      {scene_with(
           R"("camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0], "up": [0, 0, 2e11]}}, )",
           cube),
       "camera.look_at.up: 2e+11 is beyond ±1e11"},
      {scene_with(
           camera,
           R"({"shape": {"generator": "cube"}, "material": "m", "transform": {"translate": [0, 0, -1e19]}})"),
       "objects.o.transform.translate: -1e+19 is beyond ±1e11"},
      {scene_with(camera,
                  R"({"shape": {"generator": "cube"}, "material": "m", "transform": {"scale": 1e300}})"),
       "objects.o.transform.scale: 1e+300 is beyond ±1e11"},
      // Each within the bound, together beyond it: the world-space vertices are checked.
      {scene_with(
           camera,
           R"({"shape": {"generator": "cube"}, "material": "m", "transform": {"scale": 1e6, "translate": [1e11, 0, 0]}})"),
       "objects.o.transform: vertex 1 in world space: 1.00001e+11 is beyond ±1e11"},
      {scene_with(
           camera,
           R"({"shape": {"generator": "heightfield", "resolution": [2, 2], "heights": [0, 0, 1e300, 0]}, "material": "m"})"),
       "objects.o.shape.heights: 1e+300 is beyond ±1e11"},
      {scene_with(camera, cube, R"(, "emitters": {"bulb": {"type": "point", "position": [0, 0, 1e20]}})"),
       "emitters.bulb.position: 1e+20 is beyond ±1e11"},
      {scene_with(
           camera, cube,
           R"(, "emitters": {"sun": {"type": "vmf_directional", "direction": [1e308, 1e308, 1e308]}})"),
       "emitters.sun.direction: 1e+308 is beyond ±1e11"},
      // Integers beyond int64 are not wrapped around into range.
      {scene_with(
           R"("camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}, "size": [18446744073709551615, 8]}, )",
           cube),
       "camera.size: width and height must be between 1 and 8192"},
      {scene_with(
           R"("camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}, "size": [4294967304, 8]}, )",
           cube),
       "camera.size: width and height must be between 1 and 8192"},
      {scene_with(camera,
                  R"({"shape": {"generator": "disk", "segments": 65536, "rings": 4096}, "material": "m"})"),
       "objects.o.shape.segments: 65536 segments and 4096 rings would make 536805376 triangles"},
  };
  for (const auto& c : cases) {
    const std::string error = error_of(c.text);
    EXPECT_EQ(error.rfind("bad.json: ", 0), 0u) << error;
    EXPECT_NE(error.find(c.message), std::string::npos) << "expected '" << c.message << "', got: " << error;
  }
  EXPECT_NE(
      error_of(scene_with(R"("camera": {"look_at": {"origin": [1e19, 0, 0], "target": [0, 0, 0]}}, )", cube))
          .find("the largest coordinate the renderer can trace (Embree intersects in float"),
      std::string::npos);
  // At the bound, and with angles of any size, the scene loads and every world-space value is finite.
  const Scene ok = load_scene_from_text(
      scene_with(
          R"("camera": {"look_at": {"origin": [0, -1e11, 0], "target": [0, 0, 0], "up": [0, 0, 1]}}, )",
          R"({"shape": {"generator": "sphere", "subdivisions": 1}, "material": "m",
                     "transform": {"rotate": [1e308, -1.7976931348623157e308, 4e300], "scale": [1e-8, 1e11, 1]}})"),
      "ok.json");
  for (const Mesh& m : ok.meshes) {
    for (const Vec3d& p : m.positions) EXPECT_TRUE(std::isfinite(length(p)));
    for (const Vec3d& n : m.normals) EXPECT_NEAR(length(n), 1.0, 1e-12);
  }
}

}  // namespace vg
