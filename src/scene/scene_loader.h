#pragma once
// JSON scene files (DESIGN.md § Scene file). Strict: unknown keys, wrong types, missing or broken meshes are
// SceneErrors whose message names the file and the key.
#include <nlohmann/json.hpp>
#include <string>

#include "scene/scene.h"

namespace vg {

/// Loads a scene file; mesh paths are relative to the scene file's folder.
Scene load_scene(const std::string& path);
/// Loads a scene from JSON text (path is used for messages and relative mesh paths).
Scene load_scene_from_text(const std::string& text, const std::string& path);

/// A camera object as a scene's "camera" (look_at, fov, size, filter), checked as the loader checks it;
/// messages name `file` and the key path `where` (e.g. "views[2]").
Camera load_camera(const nlohmann::json& camera, const std::string& file, const std::string& where);

/// FNV-1a, 64 bit: stable across runs and machines (cache keys).
uint64_t fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ULL);

}  // namespace vg
