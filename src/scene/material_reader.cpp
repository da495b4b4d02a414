#include "scene/material_reader.h"

#include <tuple>

namespace vg {

using nlohmann::json;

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

}  // namespace vg
