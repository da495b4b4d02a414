#pragma once
// SceneState<T>: every scene quantity a parameter can move, in the scalar type T. Built from the θ₀ scene by
// lift(), then changed by apply_parameter() (parameters.h). With T = double at θ₀ ± h it is the exact scene
// for finite differences; with T = Jet it carries the tangent at θ₀ for forward-mode AD.
#include <vector>

#include "core/frame.h"
#include "scene/scene.h"

namespace vg {

template <class T>
struct MaterialState {
  Vec3<T> albedo, specular;
  T roughness, ior;
  /// Not a quantity θ moves, but every Bsdf<T> is built from a MaterialState: carried here, the
  /// distribution reaches every integrator that shades with the state.
  MicrofacetDistribution distribution = MicrofacetDistribution::kGgx;
  /// A diffuse albedo texture's texels (row-major, texture_nx × texture_ny; empty: `albedo` is uniform),
  /// looked up by albedo_at() (render/albedo_texture.h).
  std::vector<Vec3<T>> texels;
  int texture_nx = 0, texture_ny = 0;
};

template <class T>
struct EmitterState {
  Vec3<T> radiance;
  Vec3<T> position;  ///< point lights
};

template <class T>
struct CameraState {
  Vec3<T> origin;
  Vec3<double> forward, right, up;  ///< orientation (parameters translate the camera, never turn it)
  double tan_half_fov_x = 1, tan_half_fov_y = 1;
};

template <class T>
struct SceneState {
  using Scalar = T;
  std::vector<std::vector<Vec3<T>>> positions;  ///< per mesh
  std::vector<std::vector<Vec3<T>>> normals;    ///< per mesh, empty for flat-shaded meshes
  std::vector<MaterialState<T>> materials;
  std::vector<EmitterState<T>> emitters;
  CameraState<T> camera;
};

inline CameraState<double> camera_basis(const Camera& c) {
  CameraState<double> s;
  s.origin = c.origin;
  s.forward = normalize(c.target - c.origin);
  s.right = normalize(cross(s.forward, c.up));
  s.up = cross(s.right, s.forward);
  s.tan_half_fov_x = std::tan(deg_to_rad(c.fov_deg) / 2);
  s.tan_half_fov_y = s.tan_half_fov_x * double(c.height) / double(c.width);
  return s;
}

/// Per mesh, whether any vertex carries a derivative (the meshes the parameter moves).
template <class T>
std::vector<char> moving_meshes(const SceneState<T>& s) {
  std::vector<char> moves(s.positions.size(), 0);
  for (size_t m = 0; m < s.positions.size(); ++m)
    for (size_t i = 0; i < s.positions[m].size() && !moves[m]; ++i)
      moves[m] = has_derivative(s.positions[m][i]);
  return moves;
}

/// Whether θ moves nothing but mesh vertices (no material, emitter or camera quantity): then an integral
/// whose inputs carry no derivative and whose rays met only still meshes is constant in θ, and integrators
/// may evaluate it in double.
template <class T>
bool only_geometry_moves(const SceneState<T>& s) {
  // MaterialState: 8 numbers, the microfacet distribution (a discrete choice no parameter moves), the
  // texels and their grid size.
  static_assert(
      sizeof(MaterialState<double>) == 9 * sizeof(double) + sizeof(std::vector<Vec3d>) + 2 * sizeof(int) &&
          sizeof(EmitterState<double>) == 6 * sizeof(double) &&
          sizeof(CameraState<double>) == 14 * sizeof(double),
      "a new material, emitter or camera quantity must be checked here");
  for (const MaterialState<T>& m : s.materials) {
    if (has_derivative(m.albedo) || has_derivative(m.roughness) || has_derivative(m.specular) ||
        has_derivative(m.ior))
      return false;
    for (const Vec3<T>& t : m.texels)
      if (has_derivative(t)) return false;
  }
  for (const EmitterState<T>& e : s.emitters)
    if (has_derivative(e.radiance) || has_derivative(e.position)) return false;
  return !has_derivative(s.camera.origin);
}

/// A material at θ₀ in scalar type T.
template <class T>
MaterialState<T> material_state(const Material& mat) {
  std::vector<Vec3<T>> texels(mat.texture.texels.begin(), mat.texture.texels.end());
  return {Vec3<T>(mat.albedo), Vec3<T>(mat.specular), T(mat.roughness), T(mat.ior),
          mat.distribution,    std::move(texels),     mat.texture.nx,   mat.texture.ny};
}

/// The scene at θ₀ in scalar type T (no derivatives yet).
template <class T>
SceneState<T> lift(const Scene& scene) {
  SceneState<T> s;
  s.positions.resize(scene.meshes.size());
  s.normals.resize(scene.meshes.size());
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    s.positions[m].assign(mesh.positions.size(), Vec3<T>());
    for (size_t i = 0; i < mesh.positions.size(); ++i) s.positions[m][i] = Vec3<T>(mesh.positions[i]);
    s.normals[m].assign(mesh.normals.size(), Vec3<T>());
    for (size_t i = 0; i < mesh.normals.size(); ++i) s.normals[m][i] = Vec3<T>(mesh.normals[i]);
  }
  for (const auto& mat : scene.materials) s.materials.push_back(material_state<T>(mat));
  for (const auto& e : scene.emitters) s.emitters.push_back({Vec3<T>(e.radiance), Vec3<T>(e.position)});
  CameraState<double> basis = camera_basis(scene.camera);
  s.camera.origin = Vec3<T>(basis.origin);
  s.camera.forward = basis.forward, s.camera.right = basis.right, s.camera.up = basis.up;
  s.camera.tan_half_fov_x = basis.tan_half_fov_x, s.camera.tan_half_fov_y = basis.tan_half_fov_y;
  return s;
}

/// s with every scalar mapped by f (T → U): the camera's orientation, fields of view and texture sizes kept.
/// Given s as an rvalue, f is handed each scalar as a non-const reference and may move from it.
template <class U, class State, class F>
SceneState<U> convert_state(State&& s, const F& f) {
  SceneState<U> v;
  auto vec3 = [&](auto& a) { return Vec3<U>(f(a.x), f(a.y), f(a.z)); };
  auto vec = [&](auto& a) {
    std::vector<Vec3<U>> out(a.size());
    for (size_t i = 0; i < a.size(); ++i) out[i] = vec3(a[i]);
    return out;
  };
  for (auto& m : s.positions) v.positions.push_back(vec(m));
  for (auto& m : s.normals) v.normals.push_back(vec(m));
  for (auto& m : s.materials)
    v.materials.push_back({vec3(m.albedo), vec3(m.specular), f(m.roughness), f(m.ior), m.distribution,
                           vec(m.texels), m.texture_nx, m.texture_ny});
  for (auto& e : s.emitters) v.emitters.push_back({vec3(e.radiance), vec3(e.position)});
  v.camera.origin = vec3(s.camera.origin);
  v.camera.forward = s.camera.forward, v.camera.right = s.camera.right, v.camera.up = s.camera.up;
  v.camera.tan_half_fov_x = s.camera.tan_half_fov_x, v.camera.tan_half_fov_y = s.camera.tan_half_fov_y;
  return v;
}

/// The values of s without their derivatives: for T a Jet, the scene at the θ where s was taken.
template <class T>
SceneState<double> values_of(const SceneState<T>& s) {
  return convert_state<double>(s, [](const T& x) { return value(x); });
}

}  // namespace vg
