#pragma once
// The coordinates the renderer can trace. Embree intersects in float, and its triangle test (Plücker, robust
// mode) works with the vertices relative to the ray origin: with every coordinate within ±B these are at most
// 2B per component, the edges 4B, the unnormalised normal Ng = e × e' at most 32 B² and the distance's
// numerator T = 2 (v · Ng) at most 384 B³. T must stay below FLT_MAX ≈ 3.4e38: B ≤ 9.6e11. The bound is
// B = 1e11, a factor of about 1000 below, for the sums and products the traversal adds on the way
// ((box − origin) / direction, U + V + W) and for ray origins a ray offset off a surface. It is far inside
// Embree's own limit on ray origins (|org| ≤ 1.8e18, which it asserts, aborting the process: the crash of
// camera origins of 1e19), and a hit distance of a few B is finite in float.
//
// The scene loader refuses anything beyond it — world-space vertices after transform, subdivision and
// displacement, object-space vertices, camera origin, target and up, translations and scales, point-light
// positions and light directions — naming the key and this bound.
#include <string>

#include "core/vec3.h"
#include "scene/scene_state.h"

namespace vg {

constexpr double kMaxCoordinate = 1e11;

/// |x| ≤ kMaxCoordinate (false for NaN and ±∞).
inline bool traceable(double x) { return x >= -kMaxCoordinate && x <= kMaxCoordinate; }
inline bool traceable(const Vec3d& v) { return traceable(v.x) && traceable(v.y) && traceable(v.z); }

/// "<x> is beyond ±1e+11, the coordinates the renderer can trace (…why…)", or "<x> is not a finite number".
std::string untraceable_message(double x);
/// The same for the first component of v that is not traceable.
std::string untraceable_message(const Vec3d& v);

/// "" if every coordinate of s (vertices, camera origin, point lights) is traceable, else what is not:
/// "camera origin: …", "mesh 'name' vertex 12: …", "emitter 'bulb' position: …".
std::string first_untraceable(const Scene& scene, const SceneState<double>& s);

}  // namespace vg
