#include "scene/scene_loader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <tuple>
#include <utility>

#include "core/atomic_file.h"
#include "scene/coordinate_bound.h"
#include "scene/displace.h"
#include "scene/json_reader.h"
#include "scene/mesh_file.h"
#include "scene/parameters.h"
#include "scene/scene_state.h"
#include "scene/subdivide.h"
#include "scene/teapot.h"
#include "scene/tree_shape.h"

namespace vg {

uint64_t fnv1a(const std::string& bytes, uint64_t h) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  return h;
}

namespace {

using nlohmann::json;

// v (o's key): [a, b], two integers each in [lo, hi]; otherwise fails naming the key with message.
std::pair<int, int> integer_pair(const JsonObject& o, const std::string& key, const json& v, int lo, int hi,
                                 const char* message) {
  if (!v.is_array() || v.size() != 2 || !integer_in(v[0], lo, hi) || !integer_in(v[1], lo, hi))
    o.fail(key, message);
  return {v[0].get<int>(), v[1].get<int>()};
}

// Rotation by Euler angles in degrees, applied about x, then y, then z. Angles are reduced to (−360, 360)
// first (exactly: fmod is), so that an angle of any finite size is a rotation, not ∞ radians and NaN.
Vec3d rotate_euler(const Vec3d& v, const Vec3d& deg) {
  Vec3d r = v;
  for (int axis = 0; axis < 3; ++axis) {
    double a = deg_to_rad(std::fmod(deg[axis], 360.0)), c = std::cos(a), s = std::sin(a);
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    double ri = c * r[i] - s * r[j], rj = s * r[i] + c * r[j];
    r[i] = ri, r[j] = rj;
  }
  return r;
}

struct Transform {
  Vec3d translate{0.0}, rotate{0.0}, scale{1.0};
};

Transform read_transform(JsonObject& obj) {
  Transform t;
  if (!obj.get("transform")) return t;
  JsonObject tr = obj.object("transform");
  t.translate = tr.coordinates("translate", Vec3d(0.0));
  t.rotate = tr.vec3("rotate", Vec3d(0.0));
  if (const json* s = tr.get("scale")) {
    if (s->is_number())
      t.scale = Vec3d(tr.number("scale"));
    else
      t.scale = tr.vec3("scale");
    for (int c = 0; c < 3; ++c)
      if (!(std::abs(t.scale[c]) > 1e-9)) tr.fail("scale", "must be non-zero");
    if (!traceable(t.scale)) tr.fail("scale", untraceable_message(t.scale));
  }
  tr.finish();
  return t;
}

// Optional keys of every generator shape, applied in this order after the generator: "subdivide": k (Loop),
// then "displace": either {"amplitude", "seed"} (a random displacement along the normals) or {"controls":
// [nx, ny], "scale": s} (a displacement map whose control values are parameters, scene.h).
struct ShapeModifiers {
  int subdivide = 0;
  bool displace = false;
  double amplitude = 0;
  int seed = 0;
  int controls_nx = 0, controls_ny = 0;  ///< displacement map (0: none)
  double controls_scale = 0;
};

ShapeModifiers read_modifiers(JsonObject& sh) {
  ShapeModifiers m;
  m.subdivide = sh.integer("subdivide", 0, 0, 6);
  if (sh.get("displace")) {
    JsonObject d = sh.object("displace");
    if (const json* c = d.get("controls")) {
      if (d.has("amplitude"))
        d.fail("controls", "give amplitude (random) or controls (parameters), not both");
      std::tie(m.controls_nx, m.controls_ny) =
          integer_pair(d, "controls", *c, 2, 64, "expected [nx, ny], control nodes per side, each 2–64");
      m.controls_scale = d.number("scale", 0.1);
      if (!(m.controls_scale > 0 && m.controls_scale <= 1))
        d.fail("scale", "must be in (0, 1] (object units)");
      d.finish();
      return m;
    }
    m.displace = true;
    m.amplitude = d.number("amplitude");
    if (!(m.amplitude >= 0 && m.amplitude < 1)) d.fail("amplitude", "must be in [0, 1) (object units)");
    m.seed = d.integer("seed", 0, 0, std::numeric_limits<int>::max());
    d.finish();
  }
  return m;
}

// Called after sh.finish(), so that a misspelt key is reported before a long subdivision.
ShapeData apply_modifiers(const JsonObject& sh, const ShapeModifiers& m, ShapeData s) {
  if (m.subdivide > 0) {
    const double triangles = double(s.triangles.size()) * std::pow(4.0, m.subdivide);
    if (triangles > double(kMaxSubdividedTriangles))
      sh.fail("subdivide", std::to_string(m.subdivide) + " levels would make " +
                               std::to_string(int64_t(triangles)) + " triangles (at most " +
                               std::to_string(kMaxSubdividedTriangles) + ")");
    try {
      s = loop_subdivide(s, m.subdivide);
    } catch (const std::exception& e) {
      sh.fail("subdivide", e.what());
    }
  }
  if (m.displace) s = displace_along_normals(std::move(s), m.amplitude, uint64_t(m.seed));
  return s;
}

// A displacement map's per-vertex uv and direction (the normal times the scale), in object space (the caller
// takes the directions to world space). Vertices at one position move as one: the first one's uv, their
// summed normal. The sphere has no uv: it gets longitude and colatitude, with u wrapping.
DisplacementControls object_displacement(ShapeData& s, const ShapeModifiers& m, bool sphere,
                                         const JsonObject& sh) {
  if (!sphere && s.uvs.empty())
    sh.fail("displace",
            "controls need the shape's uv: the sphere, or a generator with uv (rectangle, disk, "
            "cylinder, teapot; not after \"subdivide\")");
  if (s.normals.empty()) set_smooth_normals(s);
  DisplacementControls dc;
  dc.nx = m.controls_nx, dc.ny = m.controls_ny, dc.wrap_u = sphere;
  const std::vector<uint32_t> rep = weld_coincident_vertices(s.positions);
  dc.weld = rep;
  std::vector<Vec3d> summed(s.positions.size(), Vec3d(0.0));
  for (size_t v = 0; v < rep.size(); ++v) summed[rep[v]] += s.normals[v];
  for (size_t v = 0; v < rep.size(); ++v) {
    const Vec3d& p = s.positions[rep[v]];
    dc.uv.push_back(sphere ? Vec2d{std::atan2(p.y, p.x) / (2 * kPi) + 0.5,
                                   std::acos(std::clamp(p.z / length(p), -1.0, 1.0)) / kPi}
                           : s.uvs[rep[v]]);
    const double n = length(summed[rep[v]]);
    dc.direction.push_back(n > 0 ? summed[rep[v]] * (m.controls_scale / n) : Vec3d(0.0));
  }
  return dc;
}

// `controls` receives a heightfield's control grid size (its `up` is set by the caller, in world space),
// `displacement` a displacement map in object space.
ShapeData read_shape(JsonObject& obj, const std::filesystem::path& base_dir, uint64_t& hash,
                     HeightControls& controls, DisplacementControls& displacement) {
  JsonObject sh = obj.object("shape");
  ShapeData s;
  const bool is_file = sh.has("mesh");
  if (is_file == sh.has("generator")) sh.fail("", "give exactly one of \"mesh\" or \"generator\"");
  if (is_file) {
    std::string file = sh.string("mesh");
    std::filesystem::path p = base_dir / file;
    try {
      s = read_mesh_file(p.string());
      hash = fnv1a(read_text_file(p.string()), hash);
    } catch (const std::exception& e) {
      sh.fail("mesh", e.what());
    }
    sh.finish();
    return s;
  }
  std::string gen = sh.string("generator");
  const ShapeModifiers modifiers = read_modifiers(sh);
  if (gen == "rectangle")
    s = make_rectangle();
  else if (gen == "disk") {
    const int segments = sh.integer("segments", 64, 3, 1 << 16), rings = sh.integer("rings", 4, 1, 1 << 12);
    // Each key's range alone allows 536M triangles: cap the product as subdivision is capped.
    const int64_t triangles = int64_t(segments) * (2 * int64_t(rings) - 1);
    if (triangles > int64_t(kMaxSubdividedTriangles))
      sh.fail("segments", std::to_string(segments) + " segments and " + std::to_string(rings) +
                              " rings would make " + std::to_string(triangles) + " triangles (at most " +
                              std::to_string(kMaxSubdividedTriangles) + ")");
    s = make_disk(segments, rings);
  } else if (gen == "cube")
    s = make_cube();
  else if (gen == "sphere") {
    if (sh.has("frequency") && sh.has("subdivisions"))
      sh.fail("frequency", "give either subdivisions or frequency, not both");
    s = sh.has("frequency") ? make_geodesic_sphere(sh.integer("frequency", 1, 1, 600))
                            : make_icosphere(sh.integer("subdivisions", 3, 0, 9));
  } else if (gen == "uv_sphere")
    s = make_uv_sphere(sh.integer("segments", 64, 3, 4096), sh.integer("rings", 32, 2, 4096));
  else if (gen == "cylinder")
    s = make_cylinder(sh.integer("segments", 64, 3, 1 << 20), sh.boolean("capped", true));
  else if (gen == "heightfield") {
    const json& res = sh.require("resolution");
    if (!res.is_array() || res.size() != 2 || !res[0].is_number_integer() || !res[1].is_number_integer())
      sh.fail("resolution", "expected [nx, ny] (integers)");
    if (!integer_in(res[0], 2, 4096) || !integer_in(res[1], 2, 4096))
      sh.fail("resolution", "each must be between 2 and 4096");
    const int nx = res[0].get<int>(), ny = res[1].get<int>();
    const json& h = sh.require("heights");
    if (!h.is_array() || h.size() != size_t(nx) * ny)
      sh.fail("heights", "expected an array of nx * ny = " + std::to_string(nx * ny) + " numbers");
    std::vector<double> heights;
    for (const auto& v : h) {
      if (!v.is_number() || !std::isfinite(v.get<double>())) sh.fail("heights", "expected finite numbers");
      if (!traceable(v.get<double>())) sh.fail("heights", untraceable_message(v.get<double>()));
      heights.push_back(v.get<double>());
    }
    s = make_heightfield(nx, ny, heights);
    if (const json* c = sh.get("controls")) {
      std::tie(controls.nx, controls.ny) =
          integer_pair(sh, "controls", *c, 2, 64, "expected [cx, cy], control nodes per side, each 2–64");
      if (modifiers.subdivide > 0 || modifiers.displace || modifiers.controls_nx > 0)
        sh.fail("controls", "height controls need the grid's uvs: no \"subdivide\" or \"displace\"");
    }
  } else if (gen == "teapot") {
    s = make_teapot(sh.integer("resolution", 8, 2, 256));
  } else if (gen == "tree") {
    s = make_tree(sh.integer("leaves", 10000, 1, 2'000'000),
                  uint64_t(sh.integer("seed", 0, 0, std::numeric_limits<int>::max())));
  } else {
    sh.fail("generator", "unknown generator '" + gen +
                             "' (rectangle, disk, cube, sphere, cylinder, heightfield, teapot, tree)");
  }
  sh.finish();
  s = apply_modifiers(sh, modifiers, std::move(s));
  if (modifiers.controls_nx > 0)
    displacement = object_displacement(s, modifiers, gen == "sphere" || gen == "uv_sphere", sh);
  return s;
}

// A normal under the scale (the inverse transpose: n / scale), of unit length. A very large or small scale
// can take |n / scale|² out of double's range, so such a vector is divided by its largest component first.
Vec3d scaled_normal(const Vec3d& n, const Vec3d& scale) {
  Vec3d v = n / scale;
  const double largest = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (!(largest > 1e-100 && largest < 1e100)) v = v / largest;
  return normalize(v);
}

Mesh to_world(const ShapeData& s, const Transform& t) {
  Mesh m;
  for (const auto& p : s.positions) m.positions.push_back(rotate_euler(p * t.scale, t.rotate) + t.translate);
  for (const auto& n : s.normals) m.normals.push_back(rotate_euler(scaled_normal(n, t.scale), t.rotate));
  m.uvs = s.uvs;
  m.triangles = s.triangles;
  // A mirroring scale flips the winding: restore outward-facing geometric normals.
  if (t.scale.x * t.scale.y * t.scale.z < 0)
    for (auto& tri : m.triangles) std::swap(tri[1], tri[2]);
  Vec3d lo(1e300), hi(-1e300);
  for (const auto& p : m.positions)
    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
  m.centre = (lo + hi) * 0.5;
  return m;
}

// camera.filter: {"type": "box"} (1 px), {"type": "tent", "radius": r}, or the Gaussian, {"type": "gaussian",
// "stddev": σ, "radius": r}, which is also what a filter without "type" means.
FilterSpec read_filter(JsonObject f) {
  FilterSpec spec;
  const std::string type = f.string("type", "gaussian");
  if (type == "box") {
    spec.type = FilterType::kBox;
    spec.radius = 0.5;
  } else if (type == "tent") {
    spec.type = FilterType::kTent;
    spec.radius = f.number("radius", 1.0);
    if (!(spec.radius >= 0.5 && spec.radius <= 16)) f.fail("radius", "must be in [0.5, 16] pixels");
  } else if (type == "gaussian") {
    spec.type = FilterType::kGaussian;
    spec.stddev = f.number("stddev", 0.5);
    spec.radius = f.number("radius", 3 * spec.stddev);
    if (!(spec.stddev > 0.05 && spec.stddev <= 4)) f.fail("stddev", "must be in (0.05, 4]");
    if (!(spec.radius > spec.stddev && spec.radius <= 16))
      f.fail("radius", "must be larger than stddev and at most 16");
  } else {
    f.fail("type", "unknown filter type '" + type + "' (box, tent, gaussian)");
  }
  f.finish();
  return spec;
}

Material read_material(JsonObject m, const std::string& name) {
  Material mat;
  mat.name = name;
  std::string type = m.string("type");
  auto in_unit = [&](const char* key, const Color& c) {
    for (int i = 0; i < 3; ++i)
      if (c[i] < 0 || c[i] > 1) m.fail(key, "each channel must be in [0, 1]");
  };
  if (type == "diffuse") {
    mat.type = MaterialType::kDiffuse;
    if (const json* a = m.get("albedo"); a && a->is_object()) {
      JsonObject albedo = m.object("albedo");
      JsonObject t = albedo.object("texture");
      albedo.finish();
      std::tie(mat.texture.nx, mat.texture.ny) =
          integer_pair(t, "resolution", t.require("resolution"), 1, 1024,
                       "expected [nx, ny], texels per side, each 1–1024");
      const Color value = t.color("value", Color(0.5));
      for (int i = 0; i < 3; ++i)
        if (value[i] < 0 || value[i] > 1) t.fail("value", "each channel must be in [0, 1]");
      t.finish();
      mat.texture.texels.assign(size_t(mat.texture.nx) * mat.texture.ny, value);
      mat.albedo = value;
    } else {
      mat.albedo = m.color("albedo", Color(0.5));
      in_unit("albedo", mat.albedo);
    }
    if (m.has("distribution")) m.fail("distribution", "only roughconductor and roughdielectric have one");
  } else if (type == "roughconductor" || type == "roughdielectric") {
    mat.roughness = m.number("roughness");
    if (mat.roughness < 1e-3 || mat.roughness > 1)
      m.fail("roughness", "microfacet alpha must be in [0.001, 1]");
    const std::string distribution = m.string("distribution", "ggx");
    if (distribution == "beckmann")
      mat.distribution = MicrofacetDistribution::kBeckmann;
    else if (distribution != "ggx")
      m.fail("distribution", "unknown distribution '" + distribution + "' (ggx, beckmann)");
    if (type == "roughconductor") {
      mat.type = MaterialType::kRoughConductor;
      mat.specular = m.color("specular", Color(1.0));
      in_unit("specular", mat.specular);
    } else {
      mat.type = MaterialType::kRoughDielectric;
      mat.ior = m.number("ior", 1.5);
      if (mat.ior < 1.0001 || mat.ior > 4) m.fail("ior", "must be in (1, 4]");
    }
  } else {
    m.fail("type", "unknown material type '" + type + "' (diffuse, roughconductor, roughdielectric)");
  }
  m.finish();
  return mat;
}

Color read_radiance(JsonObject& e, const char* key) {
  Color c = e.color(key, Color(1.0));
  for (int i = 0; i < 3; ++i)
    if (c[i] < 0) e.fail(key, "must not be negative");
  return c;
}

Emitter read_object_emitter(JsonObject e, const std::string& name, int mesh, const std::string& shape,
                            bool has_uvs) {
  Emitter em;
  em.name = name;
  em.mesh = mesh;
  std::string type = e.string("type");
  em.radiance = read_radiance(e, "radiance");
  if (type == "area") {
    em.type = EmitterType::kArea;
  } else if (type == "smooth_area") {
    em.type = EmitterType::kSmoothArea;
    em.band = e.number("band", 0.1);
    if (em.band <= 0 || em.band > 0.5) e.fail("band", "must be in (0, 0.5]");
    if (shape == "rectangle")
      em.falloff = Falloff::kSquare;
    else if (shape == "disk")
      em.falloff = Falloff::kDisk;
    else
      e.fail("type", "smooth_area needs a rectangle or disk shape, not '" + shape + "'");
    // The fall-off is a function of the generator's uvs, which subdivision does not keep.
    if (!has_uvs) e.fail("type", "smooth_area needs its shape's uvs: no \"subdivide\" on its shape");
  } else {
    e.fail("type", "unknown object emitter '" + type + "' (smooth_area, area)");
  }
  e.finish();
  return em;
}

Emitter read_scene_emitter(JsonObject e, const std::string& name) {
  Emitter em;
  em.name = name;
  std::string type = e.string("type");
  if (type == "constant") {
    em.type = EmitterType::kConstant;
    em.radiance = read_radiance(e, "radiance");
  } else if (type == "vmf_directional") {
    em.type = EmitterType::kVmfDirectional;
    em.radiance = read_radiance(e, "irradiance");
    Vec3d d = e.coordinates("direction");
    if (!(length(d) > 1e-9)) e.fail("direction", "must be non-zero");
    em.direction = normalize(d);
    em.kappa = e.number("kappa", 100);
    if (em.kappa < 1 || em.kappa > 1e7) e.fail("kappa", "must be in [1, 1e7]");
  } else if (type == "point") {
    em.type = EmitterType::kPoint;
    em.radiance = read_radiance(e, "intensity");
    em.position = e.coordinates("position");
  } else {
    e.fail("type",
           "unknown emitter type '" + type + "' (constant, vmf_directional, point; area lights are objects)");
  }
  e.finish();
  return em;
}

void check_name(const JsonObject& where, const std::string& name, std::set<std::string>& names) {
  if (name.empty() || name.find('.') != std::string::npos || name == "camera")
    where.fail(name, "names must be non-empty, without '.', and not 'camera'");
  if (!names.insert(name).second)
    where.fail(name, "name used twice (objects, materials, emitters share names)");
}

}  // namespace

// The "camera" object (scene files, optimize specs' views): look_at, fov, size, filter.
static Camera read_camera(JsonObject cam) {
  Camera camera;
  JsonObject look = cam.object("look_at");
  camera.origin = look.coordinates("origin");
  camera.target = look.coordinates("target");
  camera.up = look.coordinates("up", Vec3d(0, 1, 0));
  look.finish();
  if (!(length(cross(camera.target - camera.origin, camera.up)) > 1e-9))
    cam.fail("look_at", "origin, target and up must not be collinear");
  const CameraState<double> basis = camera_basis(camera);
  for (const Vec3d& axis : {basis.forward, basis.right, basis.up})
    if (!(std::abs(length(axis) - 1) < 1e-6))
      cam.fail("look_at", "origin, target and up do not give a camera frame (nearly collinear)");
  camera.fov_deg = cam.number("fov", 40);
  if (camera.fov_deg <= 0.01 || camera.fov_deg >= 179) cam.fail("fov", "must be in (0.01, 179) degrees");
  if (const json* size = cam.get("size")) {
    if (!size->is_array() || size->size() != 2 || !(*size)[0].is_number_integer() ||
        !(*size)[1].is_number_integer())
      cam.fail("size", "expected [width, height] (integers)");
    if (!integer_in((*size)[0], 1, 8192) || !integer_in((*size)[1], 1, 8192))
      cam.fail("size", "width and height must be between 1 and 8192");
    camera.width = (*size)[0].get<int>(), camera.height = (*size)[1].get<int>();
  }
  if (cam.get("filter")) camera.filter = read_filter(cam.object("filter"));
  cam.finish();
  return camera;
}

Camera load_camera(const nlohmann::json& camera, const std::string& file, const std::string& where) {
  return read_camera(JsonObject(camera, file, where));
}

Scene load_scene_from_text(const std::string& text, const std::string& path) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e999
    throw SceneError(path + ": malformed JSON (" + e.what() + ")");
  }
  Scene scene;
  scene.path = path;
  uint64_t hash = fnv1a(text);
  const auto base_dir = std::filesystem::path(path).parent_path();
  JsonObject top(root, path, "");
  top.allow_only({"camera", "render", "materials", "objects", "emitters"});
  std::set<std::string> names;

  scene.camera = read_camera(top.object("camera"));
  if (top.get("render")) {
    JsonObject r = top.object("render");
    scene.render.spp = r.integer("spp", 16, 1, 1 << 20);
    scene.render.max_depth = r.integer("max_depth", 2, 1, 64);
    r.finish();
  }
  if (top.get("materials")) {
    JsonObject mats = top.object("materials");
    for (const auto& [name, value] : top.require("materials").items()) {
      check_name(mats, name, names);
      mats.get(name);
      scene.materials.push_back(read_material(JsonObject(value, path, "materials." + name), name));
    }
  }
  JsonObject objs = top.object("objects");
  for (const auto& [name, value] : top.require("objects").items()) {
    check_name(objs, name, names);
    objs.get(name);
    JsonObject o(value, path, "objects." + name);
    std::string shape_name = "mesh";
    if (o.has("shape") && o.require("shape").is_object() && o.require("shape").contains("generator") &&
        o.require("shape")["generator"].is_string())
      shape_name = o.require("shape")["generator"].get<std::string>();
    HeightControls controls;
    DisplacementControls displacement;
    ShapeData shape = read_shape(o, base_dir, hash, controls, displacement);
    try {
      validate_shape(shape, path + ": objects." + name + ".shape");
    } catch (const std::exception& e) {
      throw SceneError(e.what());
    }
    const Transform transform = read_transform(o);
    Mesh mesh = to_world(shape, transform);
    // The shape is within the bound in object space (validate_shape), but scale and translation can take it
    // out: check what Embree will trace.
    for (size_t i = 0; i < mesh.positions.size(); ++i)
      if (!traceable(mesh.positions[i]))
        o.fail(o.has("transform") ? "transform" : "shape",
               "vertex " + std::to_string(i) + " in world space: " + untraceable_message(mesh.positions[i]));
    for (size_t i = 0; i < mesh.normals.size(); ++i)
      if (!std::isfinite(length(mesh.normals[i])))
        o.fail("transform", "vertex normal " + std::to_string(i) + " is not finite in world space");
    if (controls.nx > 0) {
      controls.up = rotate_euler(Vec3d(0, 0, 1) * transform.scale, transform.rotate);
      mesh.height_controls = controls;
    }
    if (displacement.nx > 0) {
      for (Vec3d& d : displacement.direction) d = rotate_euler(d * transform.scale, transform.rotate);
      mesh.displacement = std::move(displacement);
      // The shading normals a displacement parameter recomputes (parameters.h), here at θ₀, so that the
      // scene without derivatives and the one with them shade alike.
      recompute_smooth_normals(mesh, mesh.positions, mesh.normals);
    }
    mesh.name = name;
    mesh.shape = shape_name;
    const int mesh_index = int(scene.meshes.size());
    if (o.has("emitter")) {
      mesh.emitter = int(scene.emitters.size());
      scene.emitters.push_back(
          read_object_emitter(o.object("emitter"), name, mesh_index, shape_name, !mesh.uvs.empty()));
    }
    if (o.has("material") || mesh.emitter < 0) {
      std::string mat = o.string("material");
      mesh.material = scene.find_material(mat);
      if (mesh.material < 0) o.fail("material", "unknown material '" + mat + "'");
      // A texture is looked up at the hit's uv: without the shape's own uvs that would be the triangle's
      // barycentrics, the texture repeated on every triangle.
      if (scene.materials[mesh.material].texture.nx > 0 && mesh.uvs.empty())
        o.fail("material", "material '" + mat + "' has an albedo texture, but this shape has no uvs (" +
                               shape_name + "; textured shapes: rectangle, disk, cylinder, heightfield, " +
                               "uv_sphere, without \"subdivide\")");
    }
    o.finish();
    scene.meshes.push_back(std::move(mesh));
  }
  if (scene.meshes.empty()) top.fail("objects", "the scene has no objects");
  if (top.get("emitters")) {
    JsonObject ems = top.object("emitters");
    for (const auto& [name, value] : top.require("emitters").items()) {
      check_name(ems, name, names);
      ems.get(name);
      scene.emitters.push_back(read_scene_emitter(JsonObject(value, path, "emitters." + name), name));
    }
  }
  if (scene.emitters.empty())
    top.fail("objects", "the scene has no emitter (an object with \"emitter\", or \"emitters\")");
  top.finish();
  scene.content_hash = hash;
  try {
    prepare_emitters(scene);
  } catch (const std::exception& e) {
    throw SceneError(path + ": " + e.what());
  }
  return scene;
}

Scene load_scene(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const std::exception&) {
    throw SceneError(path + ": scene file not found or unreadable");
  }
  return load_scene_from_text(text, path);
}

}  // namespace vg
