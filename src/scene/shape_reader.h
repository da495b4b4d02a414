#pragma once
// An object's "shape": a mesh file, or a generator by name (rectangle, disk, cube, sphere, uv_sphere,
// cylinder, heightfield, teapot, tree) with its own keys, then the modifiers every generator takes
// ("subdivide", "displace").
#include <filesystem>

#include "scene/json_reader.h"
#include "scene/scene.h"
#include "scene/shapes.h"

namespace vg {

/// Reads obj's "shape" in object space; a mesh file's bytes go into `hash`. `controls` receives a
/// heightfield's control grid size (its `up` is set by the caller, in world space), `displacement` a
/// displacement map in object space.
ShapeData read_shape(JsonObject& obj, const std::filesystem::path& base_dir, uint64_t& hash,
                     HeightControls& controls, DisplacementControls& displacement);

}  // namespace vg
