#include "render/render_image.h"

#include <boost/container/static_vector.hpp>
#include <optional>

#include "render/path_tracer.h"

namespace vg {

template <class T>
RenderOutput render_image(const Scene& scene, const SceneState<T>& state, const Accel& accel, int spp,
                          uint64_t seed, const TileOptions& tiles, bool double_where_constant,
                          const AdjointTarget* adjoint) {
  const PixelFilter filter(scene.camera.filter);
  std::optional<SceneState<double>> state0;
  if (!std::is_same_v<T, double> && double_where_constant) state0 = values_of(state);
  const PathTracer<T> tracer(scene, state, accel, filter, state0 ? &*state0 : nullptr);
  constexpr int B = PathTracer<T>::kBatch;
  return render_sample_batches<T, B>(
      scene, spp, tiles,
      [&](int x, int y, uint64_t pixel, int s0, int count, Vec3<T>* out, uint64_t& rays) {
        boost::container::static_vector<SampleRng, B> rngs;
        for (int k = 0; k < count; ++k) rngs.emplace_back(seed, pixel, s0 + k);
        tracer.sample_pixel(x, y, rngs.data(), count, out, rays);
      },
      adjoint);
}

template RenderOutput render_image<double>(const Scene&, const SceneState<double>&, const Accel&, int,
                                           uint64_t, const TileOptions&, bool, const AdjointTarget*);
template RenderOutput render_image<Jet<1>>(const Scene&, const SceneState<Jet<1>>&, const Accel&, int,
                                           uint64_t, const TileOptions&, bool, const AdjointTarget*);
template RenderOutput render_image<Jet<4>>(const Scene&, const SceneState<Jet<4>>&, const Accel&, int,
                                           uint64_t, const TileOptions&, bool, const AdjointTarget*);
template RenderOutput render_image<Sparse>(const Scene&, const SceneState<Sparse>&, const Accel&, int,
                                           uint64_t, const TileOptions&, bool, const AdjointTarget*);
template RenderOutput render_image<Reverse>(const Scene&, const SceneState<Reverse>&, const Accel&, int,
                                            uint64_t, const TileOptions&, bool, const AdjointTarget*);
template RenderOutput render_image<Jet<16>>(const Scene&, const SceneState<Jet<16>>&, const Accel&, int,
                                            uint64_t, const TileOptions&, bool, const AdjointTarget*);

}  // namespace vg
