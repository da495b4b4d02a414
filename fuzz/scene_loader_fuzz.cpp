// libFuzzer target for the scene loader (scripts/fuzz builds and runs it): any bytes as a scene file give an
// error or a Scene, and a Scene renders (4×4, 1 spp, the primal), with no crash, abort, memory error, leak
// or undefined behaviour. The scene path lies in experiments/scenes/, so the shipped scenes' relative mesh
// files resolve.
//
// Half of the mutations are libFuzzer's own, on bytes; the other half are on the JSON tree (a value at a
// random place replaced by an extreme one, scaled, deleted, or copied from elsewhere), which keeps the rest
// of the scene valid: byte mutations alone ran a million inputs on the code before the coordinate bound
// without once giving a valid scene a camera origin beyond Embree's 1.8e18.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "../tests/json_places.h"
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

using nlohmann::json;

using vg::test::collect_places;

json extreme_value(std::minstd_rand& rng) {
  static const json values[] = {0,
                                -1,
                                0.5,
                                1,
                                2,
                                3,
                                -0.0,
                                1e-308,
                                5e-324,
                                1e-9,
                                1e10,
                                -1e10,
                                1e11,
                                -1e11,
                                1.5e11,
                                1e12,
                                1e19,
                                -1e19,
                                1e308,
                                -1e308,
                                uint64_t(1) << 63,
                                std::numeric_limits<int64_t>::min(),
                                ~uint64_t(0),
                                uint64_t(1) << 31,
                                (uint64_t(1) << 32) + 8,
                                "",
                                "rectangle",
                                "tree",
                                nullptr,
                                true,
                                json::array(),
                                json::object()};
  const json& v = values[rng() % std::size(values)];
  if (rng() % 4 == 0) return json::array({v, v, values[rng() % std::size(values)]});
  return v;
}

// One structural mutation of a JSON document; false if there is nothing to mutate.
bool mutate_tree(json& doc, std::minstd_rand& rng) {
  std::vector<json::json_pointer> places;
  collect_places(doc, json::json_pointer(), places);
  if (places.empty()) return false;
  const json::json_pointer at = places[rng() % places.size()];
  json& node = doc[at];
  switch (rng() % 6) {
    case 0: {  // delete
      json& parent = doc[at.parent_pointer()];
      if (parent.is_object())
        parent.erase(at.back());
      else
        parent.erase(size_t(std::stoul(at.back())));
      return true;
    }
    case 1:  // a copy of another place
      node = json(doc[places[rng() % places.size()]]);
      return true;
    case 2:  // a number scaled by a power of ten, or negated
      if (node.is_number()) {
        const double scale[] = {-1, 10, 0.1, 1e6, 1e-6, 1e18, 1e-300};
        node = node.get<double>() * scale[rng() % std::size(scale)];
        return true;
      }
      [[fallthrough]];
    default:
      node = extreme_value(rng);
      return true;
  }
}

}  // namespace

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
  std::minstd_rand rng(seed);
  if (rng() % 2 == 0) return LLVMFuzzerMutate(data, size, max_size);
  json doc = json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  std::string text;
  try {
    if (doc.is_discarded() || !mutate_tree(doc, rng)) return LLVMFuzzerMutate(data, size, max_size);
    text = doc.dump();
  } catch (const json::exception&) {  // whatever the library refuses to write
    return LLVMFuzzerMutate(data, size, max_size);
  }
  if (text.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, text.data(), text.size());
  return text.size();
}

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
