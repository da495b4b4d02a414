#include "scene/scene_loader.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <utility>

#include "core/atomic_file.h"
#include "core/hash.h"
#include "scene/camera_reader.h"
#include "scene/coordinate_bound.h"
#include "scene/emitter_reader.h"
#include "scene/json_reader.h"
#include "scene/material_reader.h"
#include "scene/mesh_file.h"
#include "scene/parameters.h"
#include "scene/scene_state.h"
#include "scene/shape_reader.h"
#include "scene/transform.h"

namespace vg {

namespace {

using nlohmann::json;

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

void check_name(const JsonObject& where, const std::string& name, std::set<std::string>& names) {
  if (name.empty() || name.find('.') != std::string::npos || name == "camera")
    where.fail(name, "names must be non-empty, without '.', and not 'camera'");
  if (!names.insert(name).second)
    where.fail(name, "name used twice (objects, materials, emitters share names)");
}

}  // namespace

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
