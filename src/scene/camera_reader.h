#pragma once
// The "camera" object of scene files and optimize specs' views: look_at, fov, size, filter.
#include <nlohmann/json.hpp>
#include <string>

#include "scene/json_reader.h"
#include "scene/scene.h"

namespace vg {

/// Reads a camera object; fails (SceneError) naming the key at fault.
Camera read_camera(JsonObject cam);
/// A camera object as a scene's "camera", checked as the loader checks it; messages name `file` and the key
/// path `where` (e.g. "views[2]").
Camera load_camera(const nlohmann::json& camera, const std::string& file, const std::string& where);

}  // namespace vg
