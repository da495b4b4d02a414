// libFuzzer target for the scene loader (scripts/fuzz builds and runs it): any bytes as a scene file give an
// error or a Scene, and a Scene renders (4×4, 1 spp, the primal), with no crash, abort, memory error, leak
// or undefined behaviour. The scene path lies in experiments/scenes/, so the shipped scenes' relative mesh
// files resolve.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "estimators/estimator.h"
#include "scene/scene_loader.h"

namespace {

// Generator sizes above these (all far inside what the loader accepts) are skipped rather than loaded: a
// tree of 2M leaves or a subdivided teapot takes seconds and gigabytes, which is the loader doing its job,
// and would only slow the search down. Inputs that are not JSON objects go to the loader as they are.
bool cheap_enough(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("objects") || !j["objects"].is_object()) return true;
  const std::pair<const char*, double> caps[] = {{"leaves", 2000},    {"resolution", 16}, {"subdivide", 2},
                                                 {"subdivisions", 5}, {"frequency", 40},  {"segments", 512},
                                                 {"rings", 64}};
  for (const auto& object : j["objects"]) {
    if (!object.is_object() || !object.contains("shape") || !object["shape"].is_object()) continue;
    const nlohmann::json& shape = object["shape"];
    for (const auto& [key, cap] : caps) {
      if (!shape.contains(key)) continue;
      const nlohmann::json& v = shape[key];
      if (v.is_number() && v.get<double>() > cap) return false;
      if (v.is_array())  // a heightfield's [nx, ny]
        for (const auto& n : v)
          if (n.is_number() && n.get<double>() > 64) return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (!cheap_enough(text)) return -1;  // not added to the corpus
  vg::Scene scene;
  try {
    scene = vg::load_scene_from_text(text, VISGRAD_SOURCE_DIR "/experiments/scenes/fuzz.json");
  } catch (const std::exception&) {
    return 0;  // refused: the loader's job
  }
  scene.camera.width = scene.camera.height = 4;
  vg::EstimateRequest request;
  request.scene = &scene;
  request.spp = 1;
  request.tiles.threads = 1;
  try {
    vg::run_estimator(vg::find_estimator("none"), request);
  } catch (const std::exception&) {
    // A render may refuse too (one clean error), but must not crash.
  }
  return 0;
}
