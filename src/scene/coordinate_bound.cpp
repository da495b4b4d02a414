#include "scene/coordinate_bound.h"

#include <cmath>
#include <cstdio>

namespace vg {

static_assert(kMaxCoordinate == 1e11, "the message below names the bound");

std::string untraceable_message(double x) {
  char text[256];
  if (!std::isfinite(x))
    std::snprintf(text, sizeof text, "%g is not a finite number", x);
  else
    std::snprintf(text, sizeof text,
                  "%g is beyond ±1e11, the largest coordinate the renderer can trace (Embree intersects in "
                  "float and multiplies three coordinates, which must stay below FLT_MAX ≈ 3.4e38)",
                  x);
  return text;
}

std::string untraceable_message(const Vec3d& v) {
  for (int c = 0; c < 3; ++c)
    if (!traceable(v[c])) return untraceable_message(v[c]);
  return "";
}

std::string first_untraceable(const Scene& scene, const SceneState<double>& s) {
  if (!traceable(s.camera.origin)) return "camera origin: " + untraceable_message(s.camera.origin);
  for (size_t m = 0; m < s.positions.size(); ++m)
    for (size_t i = 0; i < s.positions[m].size(); ++i)
      if (!traceable(s.positions[m][i]))
        return "mesh '" + scene.meshes[m].name + "' vertex " + std::to_string(i) + ": " +
               untraceable_message(s.positions[m][i]);
  for (size_t e = 0; e < s.emitters.size(); ++e)
    if (scene.emitters[e].is_delta() && !traceable(s.emitters[e].position))
      return "emitter '" + scene.emitters[e].name +
             "' position: " + untraceable_message(s.emitters[e].position);
  return "";
}

}  // namespace vg
