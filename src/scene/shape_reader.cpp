#include "scene/shape_reader.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "core/atomic_file.h"
#include "core/hash.h"
#include "scene/coordinate_bound.h"
#include "scene/displace.h"
#include "scene/mesh_file.h"
#include "scene/subdivide.h"
#include "scene/teapot.h"
#include "scene/tree_shape.h"

namespace vg {

namespace {

using nlohmann::json;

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

// The generators, by name: each reads its own keys of the shape object and makes the shape in object space
// (shapes.h). Their names make the unknown-generator message.
struct Generator {
  const char* name;
  ShapeData (*make)(JsonObject& sh, const ShapeModifiers& modifiers, HeightControls& controls);
};

ShapeData rectangle(JsonObject&, const ShapeModifiers&, HeightControls&) { return make_rectangle(); }

ShapeData disk(JsonObject& sh, const ShapeModifiers&, HeightControls&) {
  const int segments = sh.integer("segments", 64, 3, 1 << 16), rings = sh.integer("rings", 4, 1, 1 << 12);
  // Each key's range alone allows 536M triangles: cap the product as subdivision is capped.
  const int64_t triangles = int64_t(segments) * (2 * int64_t(rings) - 1);
  if (triangles > int64_t(kMaxSubdividedTriangles))
    sh.fail("segments", std::to_string(segments) + " segments and " + std::to_string(rings) +
                            " rings would make " + std::to_string(triangles) + " triangles (at most " +
                            std::to_string(kMaxSubdividedTriangles) + ")");
  return make_disk(segments, rings);
}

ShapeData cube(JsonObject&, const ShapeModifiers&, HeightControls&) { return make_cube(); }

ShapeData sphere(JsonObject& sh, const ShapeModifiers&, HeightControls&) {
  if (sh.has("frequency") && sh.has("subdivisions"))
    sh.fail("frequency", "give either subdivisions or frequency, not both");
  return sh.has("frequency") ? make_geodesic_sphere(sh.integer("frequency", 1, 1, 600))
                             : make_icosphere(sh.integer("subdivisions", 3, 0, 9));
}

ShapeData uv_sphere(JsonObject& sh, const ShapeModifiers&, HeightControls&) {
  return make_uv_sphere(sh.integer("segments", 64, 3, 4096), sh.integer("rings", 32, 2, 4096));
}

ShapeData cylinder(JsonObject& sh, const ShapeModifiers&, HeightControls&) {
  return make_cylinder(sh.integer("segments", 64, 3, 1 << 20), sh.boolean("capped", true));
}

ShapeData heightfield(JsonObject& sh, const ShapeModifiers& modifiers, HeightControls& controls) {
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
  ShapeData s = make_heightfield(nx, ny, heights);
  if (const json* c = sh.get("controls")) {
    std::tie(controls.nx, controls.ny) =
        integer_pair(sh, "controls", *c, 2, 64, "expected [cx, cy], control nodes per side, each 2–64");
    if (modifiers.subdivide > 0 || modifiers.displace || modifiers.controls_nx > 0)
      sh.fail("controls", "height controls need the grid's uvs: no \"subdivide\" or \"displace\"");
  }
  return s;
}

ShapeData teapot(JsonObject& sh, const ShapeModifiers&, HeightControls&) {
  return make_teapot(sh.integer("resolution", 8, 2, 256));
}

ShapeData tree(JsonObject& sh, const ShapeModifiers&, HeightControls&) {
  return make_tree(sh.integer("leaves", 10000, 1, 2'000'000),
                   uint64_t(sh.integer("seed", 0, 0, std::numeric_limits<int>::max())));
}

constexpr Generator kGenerators[] = {
    {"rectangle", rectangle},     {"disk", disk},           {"cube", cube},
    {"sphere", sphere},           {"uv_sphere", uv_sphere}, {"cylinder", cylinder},
    {"heightfield", heightfield}, {"teapot", teapot},       {"tree", tree}};

const Generator* find_generator(const std::string& name) {
  for (const Generator& g : kGenerators)
    if (name == g.name) return &g;
  return nullptr;
}

std::string generator_names() {
  std::string names;
  for (const Generator& g : kGenerators) names += std::string(names.empty() ? "" : ", ") + g.name;
  return names;
}

}  // namespace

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
  const Generator* g = find_generator(gen);
  if (!g) sh.fail("generator", "unknown generator '" + gen + "' (" + generator_names() + ")");
  s = g->make(sh, modifiers, controls);
  sh.finish();
  s = apply_modifiers(sh, modifiers, std::move(s));
  if (modifiers.controls_nx > 0)
    displacement = object_displacement(s, modifiers, gen == "sphere" || gen == "uv_sphere", sh);
  return s;
}

}  // namespace vg
