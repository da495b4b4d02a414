#include <gtest/gtest.h>

#include <cmath>

#include "core/atomic_file.h"
#include "scene/json_reader.h"
#include "scene/parameters.h"
#include "scene/scene_state.h"
#include "scene/shapes.h"
#include "scene/tree_shape.h"
#include "test_util.h"

namespace vg {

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

// camera.filter: box, tent and gaussian; a filter without "type" is the Gaussian it always was.
TEST(SceneLoader, PixelFilterTypes) {
  auto with_filter = [](const std::string& filter) {
    return R"({"camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}, "filter": )" + filter +
           R"(}, "objects": {)" + kLight + "}}";
  };
  auto filter_of = [&](const std::string& filter) {
    return load_scene_from_text(with_filter(filter), "f.json").camera.filter;
  };
  FilterSpec f = filter_of(R"({"type": "box"})");
  EXPECT_EQ(f.type, FilterType::kBox);
  EXPECT_EQ(f.radius, 0.5);
  EXPECT_EQ(f.describe(), "box");
  f = filter_of(R"({"type": "tent", "radius": 1.25})");
  EXPECT_EQ(f.type, FilterType::kTent);
  EXPECT_EQ(f.radius, 1.25);
  EXPECT_EQ(f.describe(), "tent (radius 1.25)");
  EXPECT_EQ(filter_of(R"({"type": "tent"})").radius, 1.0);
  f = filter_of(R"({"stddev": 0.4, "radius": 1.1})");
  EXPECT_EQ(f.type, FilterType::kGaussian);
  EXPECT_EQ(f.describe(), "gaussian (stddev 0.4, radius 1.1)");
  EXPECT_EQ(filter_of(R"({"type": "gaussian", "stddev": 0.4})").radius, 1.2000000000000002);  // 3 σ
  EXPECT_EQ(load_scene_from_text(R"({"camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}},
      "objects": {)" + kLight + "}}",
                                 "f.json")
                .camera.filter.describe(),
            "gaussian (stddev 0.5, radius 1.5)");
  auto error = [&](const std::string& filter) { return error_of(with_filter(filter)); };
  EXPECT_NE(error(R"({"type": "lanczos"})")
                .find("camera.filter.type: unknown filter type 'lanczos' (box, tent, gaussian)"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "box", "radius": 1})").find("camera.filter.radius: unknown key"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "tent", "stddev": 1})").find("camera.filter.stddev: unknown key"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "tent", "radius": 0.2})").find("camera.filter.radius: must be in [0.5, 16]"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"stddev": 0.5, "radius": 0.4})").find("camera.filter.radius: must be larger than stddev"),
      std::string::npos);
}

TEST(SceneLoader, MicrofacetDistributionKey) {
  auto scene_with = [](const std::string& material) {
    return R"({"camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}},
      "materials": {"mat": )" +
           material + R"(}, "objects": {"o": {"shape": {"generator": "cube"}, "material": "mat"}, )" +
           kLight + "}}";
  };
  auto distribution_of = [&](const std::string& material) {
    return load_scene_from_text(scene_with(material), "d.json").materials.at(0).distribution;
  };
  EXPECT_EQ(distribution_of(R"({"type": "roughconductor", "roughness": 0.1})"), MicrofacetDistribution::kGgx);
  EXPECT_EQ(distribution_of(R"({"type": "roughconductor", "roughness": 0.1, "distribution": "ggx"})"),
            MicrofacetDistribution::kGgx);
  EXPECT_EQ(distribution_of(R"({"type": "roughconductor", "roughness": 0.1, "distribution": "beckmann"})"),
            MicrofacetDistribution::kBeckmann);
  EXPECT_EQ(distribution_of(R"({"type": "roughdielectric", "roughness": 0.1, "distribution": "beckmann"})"),
            MicrofacetDistribution::kBeckmann);
  EXPECT_EQ(error_of(scene_with(R"({"type": "roughdielectric", "roughness": 0.1, "distribution": "phong"})")),
            "bad.json: materials.mat.distribution: unknown distribution 'phong' (ggx, beckmann)");
  EXPECT_EQ(error_of(scene_with(R"({"type": "roughconductor", "roughness": 0.1, "distribution": 2})"))
                .find("bad.json: materials.mat.distribution: "),
            0u);
  EXPECT_EQ(error_of(scene_with(R"({"type": "diffuse", "distribution": "beckmann"})")),
            "bad.json: materials.mat.distribution: only roughconductor and roughdielectric have one");
  EXPECT_EQ(error_of(scene_with(R"({"type": "roughconductor", "roughness": 2, "distribution": "beckmann"})")),
            "bad.json: materials.mat.roughness: microfacet alpha must be in [0.001, 1]");
}

TEST(SceneLoader, MicrofacetDistributionReachesEveryState) {
  // Every Bsdf<T> is built from a MaterialState: the distribution must survive lift, values_of and
  // apply_parameter (a parameter moving the roughness itself included).
  Scene scene = load_scene(test::scene_path("fig3_glossy.json"));
  const int metal = scene.find_material("metal");
  ASSERT_GE(metal, 0);
  scene.materials[metal].distribution = MicrofacetDistribution::kBeckmann;
  const Parameter p = find_parameter(scene, "metal.roughness");
  EXPECT_EQ(lift<double>(scene).materials[metal].distribution, MicrofacetDistribution::kBeckmann);
  EXPECT_EQ(values_of(lift<Dual>(scene)).materials[metal].distribution, MicrofacetDistribution::kBeckmann);
  EXPECT_EQ(scene_state_at<Dual>(scene, &p, Dual(0.0, 0)).materials[metal].distribution,
            MicrofacetDistribution::kBeckmann);
  EXPECT_EQ(scene_state_at<double>(scene, &p, 0.01).materials[metal].distribution,
            MicrofacetDistribution::kBeckmann);
  EXPECT_EQ(lift<double>(scene).materials[scene.find_material("object_red")].distribution,
            MicrofacetDistribution::kGgx);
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

namespace {
std::string shape_error_of(const std::string& shape) {
  const std::string scene = R"({"camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}},
    "materials": {"m": {"type": "diffuse"}},
    "objects": {"o": {"shape": )" +
                            shape + R"(, "material": "m"},
                "l": {"shape": {"generator": "rectangle"}, "emitter": {"type": "area"}}}})";
  try {
    load_scene_from_text(scene, "bad.json");
  } catch (const std::exception& e) {
    const std::string m = e.what();
    return m.find('\n') == std::string::npos ? m : "more than one line: " + m;
  }
  return "";
}
bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
}  // namespace

TEST(SceneLoader, ShapeModifiersAndNewGeneratorsRefuseBadValues) {
  EXPECT_PRED2(
      has, shape_error_of(R"({"generator": "teapot", "resolution": 128, "subdivide": 3})"),
      "bad.json: objects.o.shape.subdivide: 3 levels would make 67043328 triangles (at most 40000000)");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "cube", "subdivide": 7})"),
               "objects.o.shape.subdivide: must be between 0 and 6");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "teapot", "displace": {"amplitude": -0.01}})"),
               "bad.json: objects.o.shape.displace.amplitude: must be in [0, 1)");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "teapot", "displace": {"amplitude": 1}})"),
               "objects.o.shape.displace.amplitude: must be in [0, 1)");
  // JSON has no NaN or infinity: such text is refused as malformed, naming the file; a number too large for
  // a double likewise. (The amplitude check itself rejects NaN too: see ShapesDisplace.)
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "teapot", "displace": {"amplitude": NaN}})"),
               "bad.json: malformed JSON");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "teapot", "displace": {"amplitude": 1e999}})"),
               "bad.json: malformed JSON");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "teapot", "displace": {"amplitude": 0.1, "sead": 1}})"),
               "objects.o.shape.displace.sead: unknown key");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "teapot", "resolutoin": 8})"),
               "bad.json: objects.o.shape.resolutoin: unknown key");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "teapot", "resolution": 1})"),
               "objects.o.shape.resolution: must be between 2 and 256");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "tree", "leaves": 0})"),
               "bad.json: objects.o.shape.leaves: must be between 1 and 2000000");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "tree", "leaves": 2000001})"),
               "objects.o.shape.leaves: must be between 1 and 2000000");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "torus"})"),
               "(rectangle, disk, cube, sphere, uv_sphere, cylinder, heightfield, teapot, tree)");
  EXPECT_PRED2(has, shape_error_of(R"({"generator": "cube"}, "material": "m"},
                   "s": {"shape": {"generator": "rectangle", "subdivide": 1}, "emitter": {"type": "smooth_area"})"),
               "objects.s.emitter.type: smooth_area needs its shape's uvs");
  EXPECT_EQ(shape_error_of(R"({"generator": "teapot", "resolution": 4, "subdivide": 1,
                         "displace": {"amplitude": 0.01, "seed": 5}})"),
            "");
}

TEST(SceneLoader, ModifiersAreForGeneratorsOnly) {
  const auto dir = test::fresh_dir("shapes-mesh");
  write_text_file((dir / "tri.obj").string(), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string scene = R"({"camera": {"look_at": {"origin": [0, -3, 1], "target": [0, 0, 0]}},
    "objects": {"o": {"shape": {"mesh": "tri.obj", "subdivide": 1}},
                "l": {"shape": {"generator": "rectangle"}, "emitter": {"type": "area"}}}})";
  write_text_file((dir / "scene.json").string(), scene);
  try {
    load_scene((dir / "scene.json").string());
    ADD_FAILURE() << "loaded";
  } catch (const SceneError& e) {
    EXPECT_PRED2(has, std::string(e.what()), "scene.json: objects.o.shape.subdivide: unknown key");
  }
  std::filesystem::remove_all(dir);
}

TEST(SceneLoader, Fig10ScenesLoad) {
  const std::map<std::string, size_t> triangles = {
      {"fig10_teapot.json", 64 * 15 * 15 - 8 * 15},
      {"fig10_teapot_1m.json", (64 * 14 * 14 - 8 * 14) * 64},
      {"fig10_teapot_rough.json", (64 * 14 * 14 - 8 * 14) * 64},
      {"fig10_teapot_shadow.json", (64 * 14 * 14 - 8 * 14) * 64},
      {"fig10_tree.json", 2 * kTreeSegments * kTreeBranches + 2 * 1'250'000}};
  for (const auto& [name, count] : triangles) {
    const Scene s = load_scene(test::scene_path(name));
    const int m = std::max(s.find_mesh("teapot"), s.find_mesh("tree"));
    ASSERT_GE(m, 0) << name;
    EXPECT_EQ(s.meshes[m].triangles.size(), count) << name;
  }
}


}  // namespace vg
