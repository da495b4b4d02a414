#pragma once
// Renders a whole image with the path tracer in T: the primal and, for T = Jet<N>, N derivative images.
#include <vector>

#include "core/image.h"
#include "core/parallel_tiles.h"
#include "scene/accel.h"
#include "scene/scene_state.h"

namespace vg {

struct RenderStats {
  uint64_t rays = 0;       ///< rays traced (closest-hit and shadow)
  uint64_t nonfinite = 0;  ///< samples whose value or derivative was not finite (zeroed)
};

struct RenderOutput {
  Image primal;
  std::vector<Image> derivatives;  ///< one per derivative component of T
  RenderStats stats;
};

/// The image of scene (camera size, render.max_depth) at `state`, with `spp` samples per pixel and random
/// numbers from `seed`. Non-finite sample contributions are zeroed here, and only here, and counted.
template <class T>
RenderOutput render_image(const Scene& scene, const SceneState<T>& state, const Accel& accel, int spp,
                          uint64_t seed, const TileOptions& tiles);

/// Vertex positions of the θ₀ scene, per mesh (what Accel is built from for AD renders).
std::vector<std::vector<Vec3d>> base_positions(const Scene& scene);

}  // namespace vg
