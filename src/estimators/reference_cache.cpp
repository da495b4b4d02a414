#include "estimators/reference_cache.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/hash.h"
#include "scene/scene_loader.h"

namespace vg {

std::string reference_key(const Scene& scene, const Parameter& param, const ReferenceSettings& s) {
  char buf[512];
  // The version changes whenever the renderer's images change, so that no cached reference of the old images
  // is read: v3 since the diffuse BSDF stopped depending on wo (bsdf.h).
  std::snprintf(buf, sizeof buf,
                "fd-reference v3|%016llx|%s|%dx%d|depth %d|filter %s|eps %.17g|spp %d|seed %llu",
                (unsigned long long)scene.content_hash, param.name.c_str(), scene.camera.width,
                scene.camera.height, scene.render.max_depth, scene.camera.filter.describe().c_str(), s.eps,
                s.spp, (unsigned long long)s.seed);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)fnv1a(buf));
  return hex;
}

Reference fd_reference(const Scene& scene, const Parameter& param, const ReferenceSettings& s,
                       const TileOptions& tiles) {
  Reference ref;
  const std::string key = reference_key(scene, param, s);
  namespace fs = std::filesystem;
  const fs::path exr = fs::path(s.cache_dir) / (key + ".exr"), meta = fs::path(s.cache_dir) / (key + ".json");
  if (!s.cache_dir.empty() && fs::exists(exr) && fs::exists(meta)) {
    try {
      ref.gradient = read_exr(exr.string());
      ref.time_s = nlohmann::json::parse(read_text_file(meta.string())).at("time_s").get<double>();
      ref.from_cache = true;
      ref.path = exr.string();
      if (ref.gradient.width() == scene.camera.width && ref.gradient.height() == scene.camera.height)
        return ref;
    } catch (const std::exception&) {
      // A damaged cache entry is rendered again.
    }
  }
  EstimateRequest req;
  req.scene = &scene;
  req.params = {param};
  req.spp = s.spp;
  req.seed = s.seed;
  req.tiles = tiles;
  req.options.fd_eps = s.eps;
  Estimate e = run_estimator(find_estimator("fd"), req);
  ref.gradient = std::move(e.gradients[0]);
  // Round to float as the cache stores it, so a fresh and a cached reference give identical errors.
  for (double& v : ref.gradient.values()) v = double(float(v));
  ref.time_s = e.time_s;
  ref.from_cache = false;
  if (!s.cache_dir.empty()) {
    fs::create_directories(s.cache_dir);
    write_exr(ref.gradient, exr.string());
    nlohmann::json m = {{"scene", scene.path},
                        {"scene_hash", scene.content_hash},
                        {"param", param.name},
                        {"size", {scene.camera.width, scene.camera.height}},
                        {"max_depth", scene.render.max_depth},
                        {"estimator", "fd"},
                        {"eps", s.eps},
                        {"spp", s.spp},
                        {"seed", s.seed},
                        {"time_s", e.time_s},
                        {"nonfinite", e.nonfinite[0]}};
    write_text_file(meta.string(), m.dump(2) + "\n");
    ref.path = exr.string();
  }
  return ref;
}

}  // namespace vg
