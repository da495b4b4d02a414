#pragma once
// JSON scene files (docs/scenes.md). Strict: unknown keys, wrong types, missing or broken meshes are
// SceneErrors whose message names the file and the key. The top level and the objects are read here; each
// part by its own reader: camera_reader.h, material_reader.h, shape_reader.h (and transform.h),
// emitter_reader.h.
#include <string>

#include "scene/scene.h"

namespace vg {

/// Loads a scene file; mesh paths are relative to the scene file's folder.
Scene load_scene(const std::string& path);
/// Loads a scene from JSON text (path is used for messages and relative mesh paths).
Scene load_scene_from_text(const std::string& text, const std::string& path);

}  // namespace vg
