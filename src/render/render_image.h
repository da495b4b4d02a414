#pragma once
// Renders a whole image with the path tracer in T: the primal and, for T = Jet<N>, N derivative images.
#include <algorithm>
#include <atomic>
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
/// numbers from `seed` (the plain path tracer, through render_samples). With T a Jet and
/// double_where_constant, paths that carry no derivative are shaded in double (PathTracer): the same image
/// up to rounding, faster where the parameter moves little of what the camera sees.
template <class T>
RenderOutput render_image(const Scene& scene, const SceneState<T>& state, const Accel& accel, int spp,
                          uint64_t seed, const TileOptions& tiles, bool double_where_constant = true);

/// render_samples (below) for integrators that compute up to Batch samples of a pixel at once:
/// sample(x, y, pixel_index, first_sample, count, out, rays) fills out[0 … count) with samples
/// first_sample … first_sample + count − 1.
template <class T, int Batch, class BatchFn>
RenderOutput render_sample_batches(const Scene& scene, int spp, const TileOptions& tiles,
                                   const BatchFn& sample) {
  constexpr int N = derivative_count<T>::value;
  const int w = scene.camera.width, h = scene.camera.height;
  RenderOutput out;
  out.primal = Image(w, h);
  out.derivatives.assign(N, Image(w, h));
  std::atomic<uint64_t> rays{0}, nonfinite{0};
  for_each_tile_parallel(w, h, tiles, [&](const Tile& tile) {
    uint64_t tile_rays = 0, tile_nonfinite = 0;
    for (int y = tile.y0; y < tile.y1; ++y)
      for (int x = tile.x0; x < tile.x1; ++x) {
        const uint64_t pixel = uint64_t(y) * w + x;
        Vec3<T> sum, c[Batch];
        for (int s0 = 0; s0 < spp; s0 += Batch) {
          const int count = std::min(Batch, spp - s0);
          sample(x, y, pixel, s0, count, c, tile_rays);
          for (int k = 0; k < count; ++k) {
            if (!all_finite(c[k])) {
              ++tile_nonfinite;
              continue;
            }
            sum += c[k];
          }
        }
        const double inv = 1.0 / spp;
        out.primal.set(x, y, value(sum) * inv);
        for (int k = 0; k < N; ++k)
          out.derivatives[k].set(
              x, y, Color(derivative(sum.x, k), derivative(sum.y, k), derivative(sum.z, k)) * inv);
      }
    rays += tile_rays;
    nonfinite += tile_nonfinite;
  });
  out.stats.rays = rays;
  out.stats.nonfinite = nonfinite;
  return out;
}

/// The pixel loop shared by every integrator: sample(x, y, pixel_index, sample_index, rays) returns one
/// sample's Vec3<T> contribution. Sums in sample order (deterministic for any thread count); a sample whose
/// value or derivative is not finite is dropped here, and only here, and counted.
template <class T, class SampleFn>
RenderOutput render_samples(const Scene& scene, int spp, const TileOptions& tiles, const SampleFn& sample) {
  return render_sample_batches<T, 1>(
      scene, spp, tiles, [&](int x, int y, uint64_t pixel, int s, int, Vec3<T>* out, uint64_t& rays) {
        out[0] = sample(x, y, pixel, s, rays);
      });
}

}  // namespace vg
