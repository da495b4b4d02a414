#include "scene/parameters.h"

#include <stdexcept>

namespace vg {

namespace {

const char* kAxes[3] = {"x", "y", "z"};

Vec3d unit_axis(int axis) {
  Vec3d a(0.0);
  a[axis] = 1.0;
  return a;
}

// Rotation of v by angle (radians) about a coordinate axis.
template <class T>
Vec3<T> rotate_about_axis(const Vec3<T>& v, int axis, const T& angle) {
  T c = cos(angle), s = sin(angle);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  Vec3<T> r = v;
  r[i] = c * v[i] - s * v[j];
  r[j] = s * v[i] + c * v[j];
  return r;
}

}  // namespace

std::vector<Parameter> list_parameters(const Scene& scene) {
  std::vector<Parameter> out;
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const std::string& n = scene.meshes[m].name;
    for (int a = 0; a < 3; ++a)
      out.push_back(
          {n + ".translate." + kAxes[a], ParamKind::kObjectTranslate, int(m), a, true, "scene units"});
    for (int a = 0; a < 3; ++a)
      out.push_back({n + ".rotate." + kAxes[a], ParamKind::kObjectRotate, int(m), a, true, "degrees"});
    out.push_back({n + ".scale", ParamKind::kObjectScale, int(m), 0, true, "relative scale"});
  }
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& mat = scene.materials[i];
    if (mat.type == MaterialType::kDiffuse)
      out.push_back({mat.name + ".albedo", ParamKind::kAlbedo, int(i), 0, false, "albedo"});
    else
      out.push_back({mat.name + ".roughness", ParamKind::kRoughness, int(i), 0, false, "GGX alpha"});
  }
  for (size_t i = 0; i < scene.emitters.size(); ++i) {
    const Emitter& e = scene.emitters[i];
    out.push_back({e.name + ".radiance", ParamKind::kRadiance, int(i), 0, false, "relative radiance"});
    if (e.type == EmitterType::kPoint)
      for (int a = 0; a < 3; ++a)
        out.push_back({e.name + ".translate." + kAxes[a], ParamKind::kEmitterTranslate, int(i), a, true,
                       "scene units"});
  }
  for (int a = 0; a < 3; ++a)
    out.push_back({std::string("camera.translate.") + kAxes[a], ParamKind::kCameraTranslate, -1, a, true,
                   "scene units"});
  return out;
}

Parameter find_parameter(const Scene& scene, const std::string& name) {
  auto all = list_parameters(scene);
  std::string similar;
  const std::string prefix = name.substr(0, name.find('.'));
  for (const auto& p : all) {
    if (p.name == name) return p;
    if (p.name.rfind(prefix + ".", 0) == 0) similar += (similar.empty() ? "" : ", ") + p.name;
  }
  throw std::runtime_error(scene.path + ": unknown parameter '" + name + "'" +
                           (similar.empty() ? std::string(" (see 'visgrad params SCENE')")
                                            : " (this scene has: " + similar + ")"));
}

template <class T>
void apply_parameter(const Scene& scene, const Parameter& p, const T& theta, SceneState<T>& s) {
  switch (p.kind) {
    case ParamKind::kObjectTranslate: {
      Vec3<T> offset = Vec3<T>(unit_axis(p.axis)) * theta;
      for (auto& v : s.positions[p.target]) v += offset;
      break;
    }
    case ParamKind::kObjectRotate: {
      const Vec3<T> c(scene.meshes[p.target].centre);
      const T angle = theta * T(kPi / 180.0);
      for (auto& v : s.positions[p.target]) v = c + rotate_about_axis(v - c, p.axis, angle);
      for (auto& n : s.normals[p.target]) n = rotate_about_axis(n, p.axis, angle);
      break;
    }
    case ParamKind::kObjectScale: {
      const Vec3<T> c(scene.meshes[p.target].centre);
      const T factor = T(1.0) + theta;
      for (auto& v : s.positions[p.target]) v = c + (v - c) * factor;
      break;
    }
    case ParamKind::kAlbedo:
      s.materials[p.target].albedo += Vec3<T>(theta);
      break;
    case ParamKind::kRoughness:
      s.materials[p.target].roughness += theta;
      break;
    case ParamKind::kRadiance:
      s.emitters[p.target].radiance *= (T(1.0) + theta);
      break;
    case ParamKind::kEmitterTranslate:
      s.emitters[p.target].position += Vec3<T>(unit_axis(p.axis)) * theta;
      break;
    case ParamKind::kCameraTranslate:
      s.camera.origin += Vec3<T>(unit_axis(p.axis)) * theta;
      break;
  }
}

template void apply_parameter<double>(const Scene&, const Parameter&, const double&, SceneState<double>&);
template void apply_parameter<Dual>(const Scene&, const Parameter&, const Dual&, SceneState<Dual>&);

}  // namespace vg
