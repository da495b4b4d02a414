#include "render/render_image.h"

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
  const PixelFilter filter(scene.camera.filter_stddev, scene.camera.filter_radius);
  const PathTracer<T> tracer(scene, state, accel, filter);
  return render_samples<T>(scene, spp, tiles, [&](int x, int y, uint64_t pixel, int s, uint64_t& rays) {
    return tracer.sample_pixel(x, y, SampleRng(seed, pixel, s), rays);
  });
}

template RenderOutput render_image<double>(const Scene&, const SceneState<double>&, const Accel&, int,
                                           uint64_t, const TileOptions&);
template RenderOutput render_image<Dual>(const Scene&, const SceneState<Dual>&, const Accel&, int, uint64_t,
                                         const TileOptions&);

}  // namespace vg
