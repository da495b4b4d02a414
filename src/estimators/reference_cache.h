#pragma once
// fd reference gradients at high spp (ALGORITHMS.md §5), cached on disk keyed by everything that changes
// them: scene content (file and meshes), parameter, image size, max depth, filter, eps, spp and seed.
#include <string>

#include "estimators/estimator.h"

namespace vg {

struct ReferenceSettings {
  int spp = 1024;
  double eps = 1e-3;
  uint64_t seed = 0;
  std::string cache_dir = "results/cache";  ///< empty: no cache
};

struct Reference {
  Image gradient;
  double time_s = 0;  ///< time to render it (the original render's time when read from the cache)
  bool from_cache = false;
  std::string path;  ///< the cached EXR, when cached
};

/// The cache key (hex) of a reference.
std::string reference_key(const Scene& scene, const Parameter& param, const ReferenceSettings& settings);
/// Reads the cached reference or renders it with fd (and caches it).
Reference fd_reference(const Scene& scene, const Parameter& param, const ReferenceSettings& settings,
                       const TileOptions& tiles);

}  // namespace vg
