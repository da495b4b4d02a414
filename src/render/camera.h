#pragma once
// The pinhole camera: film position (in pixels) ↔ direction. The camera only translates under parameters,
// so its orientation is plain double.
#include "scene/scene_state.h"

namespace vg {

/// Unit direction through film position (fx, fy), in pixels from the top-left corner.
template <class T>
Vec3d camera_direction(const CameraState<T>& c, const Camera& cam, double fx, double fy) {
  const double sx = 2 * fx / cam.width - 1, sy = 1 - 2 * fy / cam.height;
  return normalize(c.forward + c.right * (sx * c.tan_half_fov_x) + c.up * (sy * c.tan_half_fov_y));
}

/// Film position of direction dir (inverse of camera_direction), and cos θ to the optical axis. Returns false
/// for directions behind the camera.
template <class T>
bool film_position(const CameraState<T>& c, const Camera& cam, const Vec3<T>& dir, T& fx, T& fy,
                   T& cos_theta) {
  const T z = dot(dir, Vec3<T>(c.forward));
  if (!(value(z) > 1e-9)) return false;
  const T sx = dot(dir, Vec3<T>(c.right)) / (z * T(c.tan_half_fov_x));
  const T sy = dot(dir, Vec3<T>(c.up)) / (z * T(c.tan_half_fov_y));
  fx = (sx + T(1.0)) * T(0.5 * cam.width);
  fy = (T(1.0) - sy) * T(0.5 * cam.height);
  cos_theta = z / length(dir);
  return true;
}

}  // namespace vg
