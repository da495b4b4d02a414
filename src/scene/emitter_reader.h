#pragma once
// Emitters in a scene file: an object's "emitter" (area, smooth_area) and the "emitters" entries (constant,
// vmf_directional, point).
#include <string>

#include "scene/json_reader.h"
#include "scene/scene.h"

namespace vg {

/// The emitter of object `name` (mesh index `mesh`, generator `shape`, whether its mesh has uvs).
Emitter read_object_emitter(JsonObject e, const std::string& name, int mesh, const std::string& shape,
                            bool has_uvs);
/// An entry of the scene's "emitters".
Emitter read_scene_emitter(JsonObject e, const std::string& name);

}  // namespace vg
