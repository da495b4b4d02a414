#pragma once
// Renders a whole image with the path tracer in T: the primal and, for T = Jet<N>, N derivative images.
#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <vector>

#include "core/image.h"
#include "core/parallel_tiles.h"
#include "render/adjoint.h"
#include "scene/accel.h"
#include "scene/scene_state.h"

namespace vg {

struct RenderStats {
  uint64_t rays = 0;       ///< rays traced (closest-hit and shadow)
  uint64_t nonfinite = 0;  ///< samples whose value was not finite (dropped whole)
  /// Per derivative component k: samples whose value was finite but derivative k was not (that derivative
  /// alone dropped, so that a parameter's image does not depend on the others carried beside it).
  std::vector<uint64_t> nonfinite_derivative;
  /// Samples dropped from derivative k's image (nonfinite + nonfinite_derivative[k]).
  uint64_t nonfinite_of(int k) const {
    return nonfinite + (k < int(nonfinite_derivative.size()) ? nonfinite_derivative[k] : 0);
  }
  /// stats' counts added to these (component by component).
  void add(const RenderStats& stats) {
    rays += stats.rays, nonfinite += stats.nonfinite;
    if (nonfinite_derivative.size() < stats.nonfinite_derivative.size())
      nonfinite_derivative.resize(stats.nonfinite_derivative.size(), 0);
    for (size_t k = 0; k < stats.nonfinite_derivative.size(); ++k)
      nonfinite_derivative[k] += stats.nonfinite_derivative[k];
  }
};

struct RenderOutput {
  Image primal;
  std::vector<Image> derivatives;  ///< one per derivative component of T
  /// T = Sparse (the adjoint pass): g_k = Σ_pixels A · ∂I/∂θ_k for each of the request's parameters.
  std::vector<double> gradient;
  RenderStats stats;
};

/// The image of scene (camera size, render.max_depth) at `state`, with `spp` samples per pixel and random
/// numbers from `seed` (the plain path tracer, through render_samples). With T a Jet and
/// double_where_constant, paths that carry no derivative are shaded in double (PathTracer): the same image
/// up to rounding, faster where the parameter moves little of what the camera sees.
/// With T = Sparse, `adjoint` says what to contract the samples' derivatives with (RenderOutput::gradient).
template <class T>
RenderOutput render_image(const Scene& scene, const SceneState<T>& state, const Accel& accel, int spp,
                          uint64_t seed, const TileOptions& tiles, bool double_where_constant = true,
                          const AdjointTarget* adjoint = nullptr);

/// render_samples (below) for integrators that compute up to Batch samples of a pixel at once:
/// sample(x, y, pixel_index, first_sample, count, out, rays) fills out[0 … count) with samples
/// first_sample … first_sample + count − 1.
template <class T, int Batch, class BatchFn>
RenderOutput render_sample_batches(const Scene& scene, int spp, const TileOptions& tiles,
                                   const BatchFn& sample, const AdjointTarget* adjoint = nullptr);

/// Samples 0 … spp − 1 of pixel (x, y), Batch at a time (sample as render_sample_batches takes it):
/// on_sample(c) for each whose value is finite, in sample order, the others counted in nonfinite; returns the
/// sum of the finite values.
template <class T, int Batch, class BatchFn, class OnSample>
Color sum_pixel_samples(int x, int y, uint64_t pixel, int spp, const BatchFn& sample, uint64_t& rays,
                        uint64_t& nonfinite, OnSample&& on_sample) {
  Vec3<T> c[Batch];
  Color sum;
  for (int s0 = 0; s0 < spp; s0 += Batch) {
    const int count = std::min(Batch, spp - s0);
    sample(x, y, pixel, s0, count, c, rays);
    for (int k = 0; k < count; ++k) {
      const Color v = value(c[k]);
      if (!all_finite(v)) {
        ++nonfinite;
        continue;
      }
      sum += v;
      on_sample(c[k]);
    }
  }
  return sum;
}

/// The adjoint pass's pixel loop: as below, but each sample's partials, weighted by the adjoint of its pixel,
/// go to the gradient of the parameters they belong to (render/adjoint.h) instead of to images. T = Sparse
/// carries them forward; T = Reverse records each batch of samples on the thread's tape, which is swept back
/// from each sample.
template <class T, int Batch, class BatchFn>
RenderOutput render_adjoint_batches(const Scene& scene, int spp, const TileOptions& tiles,
                                    const BatchFn& sample, const AdjointTarget& target) {
  const int w = scene.camera.width, h = scene.camera.height;
  if (!target.adjoint || target.adjoint->width() != w || target.adjoint->height() != h)
    throw std::logic_error("render_adjoint_batches: the adjoint image must have the camera's size");
  if (is_reverse_v<T> && !target.leaves)
    throw std::logic_error("render_adjoint_batches: a Reverse pass needs its leaves");
  RenderOutput out;
  out.primal = Image(w, h);
  const int ts = tiles.tile_size, tiles_x = (w + ts - 1) / ts;
  GradientParts parts(size_t(tiles_x) * ((h + ts - 1) / ts));
  NonfiniteCounts nonfinite_partial(target.params);
  std::atomic<uint64_t> rays{0}, nonfinite{0};
  for_each_tile_parallel(w, h, tiles, [&](const Tile& tile) {
    GradientScratch& scratch = GradientScratch::local();
    scratch.clear();
    uint64_t tile_rays = 0, tile_nonfinite = 0;
    auto pixels = [&](const auto& begin_pixel, const auto& batch, const auto& on_sample) {
      for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
          begin_pixel();
          const uint64_t pixel = uint64_t(y) * w + x;
          const Color a = target.adjoint->get(x, y);
          const Color sum = sum_pixel_samples<T, Batch>(x, y, pixel, spp, batch, tile_rays, tile_nonfinite,
                                                        [&](const Vec3<T>& c) { on_sample(c, a); });
          out.primal.set(x, y, sum * (1.0 / spp));
        }
    };
    if constexpr (is_reverse_v<T>) {
      ReverseTape& tape = local_tape();
      const ReverseTapeScope recording(tape);
      pixels([&] { tape.begin_pixel(); },
             [&](int x, int y, uint64_t pixel, int s0, int count, Vec3<T>* c, uint64_t& r) {
               tape.begin_sample();  // a batch is recorded after what the pixel's samples share
               sample(x, y, pixel, s0, count, c, r);
             },
             [&](const Vec3<T>& c, const Color& a) {
               add_weighted_reverse(c, a, tape, *target.leaves, scratch, nonfinite_partial);
             });
    } else {
      pixels(
          [] {}, sample,
          [&](const Vec3<T>& c, const Color& a) { add_weighted_partials(c, a, scratch, nonfinite_partial); });
    }
    parts.set(size_t(tile.y0 / ts) * tiles_x + tile.x0 / ts, scratch.take());
    rays += tile_rays;
    nonfinite += tile_nonfinite;
  });
  out.gradient.assign(target.params, 0.0);
  parts.add_to(out.gradient, 1.0 / spp);
  out.stats.rays = rays;
  out.stats.nonfinite = nonfinite;
  out.stats.nonfinite_derivative = nonfinite_partial.counts();
  return out;
}

/// The forward pass's pixel loop: the primal and T's N derivative images.
template <class T, int Batch, class BatchFn>
RenderOutput render_forward_batches(const Scene& scene, int spp, const TileOptions& tiles,
                                    const BatchFn& sample) {
  constexpr int N = derivative_count<T>::value;
  const int w = scene.camera.width, h = scene.camera.height;
  RenderOutput out;
  out.primal = Image(w, h);
  out.derivatives.assign(N, Image(w, h));
  std::atomic<uint64_t> rays{0}, nonfinite{0};
  std::vector<std::atomic<uint64_t>> nonfinite_derivative(N);
  for_each_tile_parallel(w, h, tiles, [&](const Tile& tile) {
    uint64_t tile_rays = 0, tile_nonfinite = 0, tile_nonfinite_derivative[N > 0 ? N : 1] = {};
    for (int y = tile.y0; y < tile.y1; ++y)
      for (int x = tile.x0; x < tile.x1; ++x) {
        const uint64_t pixel = uint64_t(y) * w + x;
        Color dsum[N > 0 ? N : 1];
        const Color sum = sum_pixel_samples<T, Batch>(
            x, y, pixel, spp, sample, tile_rays, tile_nonfinite, [&](const Vec3<T>& c) {
              for (int d = 0; d < N; ++d) {
                const Color dv(derivative(c.x, d), derivative(c.y, d), derivative(c.z, d));
                if (all_finite(dv))
                  dsum[d] += dv;
                else
                  ++tile_nonfinite_derivative[d];
              }
            });
        const double inv = 1.0 / spp;
        out.primal.set(x, y, sum * inv);
        for (int d = 0; d < N; ++d) out.derivatives[d].set(x, y, dsum[d] * inv);
      }
    rays += tile_rays;
    nonfinite += tile_nonfinite;
    for (int d = 0; d < N; ++d) nonfinite_derivative[d] += tile_nonfinite_derivative[d];
  });
  out.stats.rays = rays;
  out.stats.nonfinite = nonfinite;
  for (int d = 0; d < N; ++d) out.stats.nonfinite_derivative.push_back(nonfinite_derivative[d]);
  return out;
}

template <class T, int Batch, class BatchFn>
RenderOutput render_sample_batches(const Scene& scene, int spp, const TileOptions& tiles,
                                   const BatchFn& sample, const AdjointTarget* adjoint) {
  if constexpr (is_sparse_v<T> || is_reverse_v<T>) {
    if (!adjoint) throw std::logic_error("render_sample_batches: an adjoint-pass render needs an adjoint");
    return render_adjoint_batches<T, Batch>(scene, spp, tiles, sample, *adjoint);
  } else {
    return render_forward_batches<T, Batch>(scene, spp, tiles, sample);
  }
}

/// The pixel loop shared by every integrator: sample(x, y, pixel_index, sample_index, rays) returns one
/// sample's Vec3<T> contribution. Sums in sample order (deterministic for any thread count); a sample whose
/// value is not finite is dropped here, and only here, and counted, and so is a non-finite derivative
/// component (from its own image only).
template <class T, class SampleFn>
RenderOutput render_samples(const Scene& scene, int spp, const TileOptions& tiles, const SampleFn& sample,
                            const AdjointTarget* adjoint = nullptr) {
  return render_sample_batches<T, 1>(
      scene, spp, tiles,
      [&](int x, int y, uint64_t pixel, int s, int, Vec3<T>* out, uint64_t& rays) {
        out[0] = sample(x, y, pixel, s, rays);
      },
      adjoint);
}

}  // namespace vg
