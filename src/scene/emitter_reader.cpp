#include "scene/emitter_reader.h"

namespace vg {

namespace {

Color read_radiance(JsonObject& e, const char* key) {
  Color c = e.color(key, Color(1.0));
  for (int i = 0; i < 3; ++i)
    if (c[i] < 0) e.fail(key, "must not be negative");
  return c;
}

}  // namespace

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

}  // namespace vg
