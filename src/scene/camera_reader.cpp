#include "scene/camera_reader.h"

#include <cmath>

#include "scene/scene_state.h"

namespace vg {

using nlohmann::json;

namespace {

// camera.filter: {"type": "box"} (1 px), {"type": "tent", "radius": r}, or the Gaussian, {"type": "gaussian",
// "stddev": σ, "radius": r}, which is also what a filter without "type" means.
FilterSpec read_filter(JsonObject f) {
  FilterSpec spec;
  const std::string type = f.string("type", "gaussian");
  if (type == "box") {
    spec.type = FilterType::kBox;
    spec.radius = 0.5;
  } else if (type == "tent") {
    spec.type = FilterType::kTent;
    spec.radius = f.number("radius", 1.0);
    if (!(spec.radius >= 0.5 && spec.radius <= 16)) f.fail("radius", "must be in [0.5, 16] pixels");
  } else if (type == "gaussian") {
    spec.type = FilterType::kGaussian;
    spec.stddev = f.number("stddev", 0.5);
    spec.radius = f.number("radius", 3 * spec.stddev);
    if (!(spec.stddev > 0.05 && spec.stddev <= 4)) f.fail("stddev", "must be in (0.05, 4]");
    if (!(spec.radius > spec.stddev && spec.radius <= 16))
      f.fail("radius", "must be larger than stddev and at most 16");
  } else {
    f.fail("type", "unknown filter type '" + type + "' (box, tent, gaussian)");
  }
  f.finish();
  return spec;
}

}  // namespace

Camera read_camera(JsonObject cam) {
  Camera camera;
  JsonObject look = cam.object("look_at");
  camera.origin = look.coordinates("origin");
  camera.target = look.coordinates("target");
  camera.up = look.coordinates("up", Vec3d(0, 1, 0));
  look.finish();
  if (!(length(cross(camera.target - camera.origin, camera.up)) > 1e-9))
    cam.fail("look_at", "origin, target and up must not be collinear");
  const CameraState<double> basis = camera_basis(camera);
  for (const Vec3d& axis : {basis.forward, basis.right, basis.up})
    if (!(std::abs(length(axis) - 1) < 1e-6))
      cam.fail("look_at", "origin, target and up do not give a camera frame (nearly collinear)");
  camera.fov_deg = cam.number("fov", 40);
  if (camera.fov_deg <= 0.01 || camera.fov_deg >= 179) cam.fail("fov", "must be in (0.01, 179) degrees");
  if (const json* size = cam.get("size")) {
    if (!size->is_array() || size->size() != 2 || !(*size)[0].is_number_integer() ||
        !(*size)[1].is_number_integer())
      cam.fail("size", "expected [width, height] (integers)");
    if (!integer_in((*size)[0], 1, 8192) || !integer_in((*size)[1], 1, 8192))
      cam.fail("size", "width and height must be between 1 and 8192");
    camera.width = (*size)[0].get<int>(), camera.height = (*size)[1].get<int>();
  }
  if (cam.get("filter")) camera.filter = read_filter(cam.object("filter"));
  cam.finish();
  return camera;
}

Camera load_camera(const nlohmann::json& camera, const std::string& file, const std::string& where) {
  return read_camera(JsonObject(camera, file, where));
}

}  // namespace vg
