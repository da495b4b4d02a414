#pragma once
// A scene file's "materials" entry: diffuse (an albedo or an albedo texture), roughconductor,
// roughdielectric.
#include <string>

#include "scene/json_reader.h"
#include "scene/scene.h"

namespace vg {

/// Reads material `name`; fails (SceneError) naming the key at fault.
Material read_material(JsonObject m, const std::string& name);

}  // namespace vg
