#include "render/render_image.h"

#include <atomic>

#include "render/path_tracer.h"

namespace vg {

std::vector<std::vector<Vec3d>> base_positions(const Scene& scene) {
  std::vector<std::vector<Vec3d>> out;
  for (const auto& m : scene.meshes) out.push_back(m.positions);
  return out;
}

template <class T>
RenderOutput render_image(const Scene& scene, const SceneState<T>& state, const Accel& accel, int spp,
                          uint64_t seed, const TileOptions& tiles) {
  constexpr int N = derivative_count<T>::value;
  const int w = scene.camera.width, h = scene.camera.height;
  RenderOutput out;
  out.primal = Image(w, h);
  out.derivatives.assign(N, Image(w, h));
  const PixelFilter filter(scene.camera.filter_stddev, scene.camera.filter_radius);
  const PathTracer<T> tracer(scene, state, accel, filter);
  std::atomic<uint64_t> rays{0}, nonfinite{0};
  for_each_pixel_parallel(w, h, tiles, [&](int x, int y) {
    const uint64_t pixel = uint64_t(y) * w + x;
    Vec3<T> sum;
    uint64_t pixel_rays = 0, pixel_nonfinite = 0;
    for (int s = 0; s < spp; ++s) {
      Vec3<T> c = tracer.sample_pixel(x, y, SampleRng(seed, pixel, s), pixel_rays);
      if (!all_finite(c)) {
        ++pixel_nonfinite;
        continue;
      }
      sum += c;
    }
    const double inv = 1.0 / spp;
    out.primal.set(x, y, value(sum) * inv);
    for (int k = 0; k < N; ++k)
      out.derivatives[k].set(x, y, Color(derivative(sum.x, k), derivative(sum.y, k), derivative(sum.z, k)) * inv);
    rays += pixel_rays;
    nonfinite += pixel_nonfinite;
  });
  out.stats.rays = rays;
  out.stats.nonfinite = nonfinite;
  return out;
}

template RenderOutput render_image<double>(const Scene&, const SceneState<double>&, const Accel&, int, uint64_t,
                                           const TileOptions&);
template RenderOutput render_image<Dual>(const Scene&, const SceneState<Dual>&, const Accel&, int, uint64_t,
                                         const TileOptions&);

}  // namespace vg
