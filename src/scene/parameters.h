#pragma once
// Differentiable scene parameters (docs/design.md § Parameters). A parameter is a curve θ ↦ scene with θ₀ =
// 0: apply_parameter() moves a SceneState<T> to θ. With T = double it is exact (finite differences); with T =
// Jet and θ seeded as a dual variable, the same code yields the tangent at θ₀ (vertex velocities, light
// velocity, material derivative), so apply and tangent cannot disagree.
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene/scene_state.h"

namespace vg {

enum class ParamKind {
  kObjectTranslate,   ///< <object>.translate.{x,y,z}: scene units
  kObjectRotate,      ///< <object>.rotate.{x,y,z}: degrees about the object's centre
  kObjectScale,       ///< <object>.scale: uniform factor 1 + θ about the object's centre
  kAlbedo,            ///< <material>.albedo: + θ on every channel
  kRoughness,         ///< <material>.roughness: + θ on the microfacet α
  kRadiance,          ///< <emitter>.radiance: factor 1 + θ
  kEmitterTranslate,  ///< <emitter>.translate.{x,y,z} (point lights; area lights move with their object)
  kCameraTranslate,   ///< camera.translate.{x,y,z}
  kHeightControl,     ///< <object>.height.<i>.<j>: heightfields with "controls"; object-space height units
  kDisplaceControl,   ///< <object>.displace.<i>.<j>: shapes with "displace": {"controls"}; units of its scale
  kAlbedoTexel,       ///< <material>.albedo.<i>.<j>: textured diffuse materials; + θ on every channel
};

struct Parameter {
  std::string name;
  ParamKind kind;
  int target = -1;  ///< mesh, material or emitter index
  int axis = 0;     ///< 0, 1, 2 for x, y, z; the control node or texel j·nx + i for the grid kinds
  /// True when θ moves a visibility discontinuity (silhouettes, shadows): naive AD misses a term.
  bool moves_discontinuity = false;
  std::string unit;  ///< what one unit of θ is
};

/// Bilinear hat weight of control node `node` (j · nx + i) of a heightfield's control grid at uv: how far
/// <object>.height.<i>.<j> lifts a vertex there, per unit of θ.
double control_weight(const HeightControls& hc, int node, const Vec2d& uv);
/// The same for a displacement map's node: bilinear over [0, 1]², or with u periodic (node nx is node 0).
double control_weight(const DisplacementControls& dc, int node, const Vec2d& uv);

/// Area-weighted vertex normals of `mesh`'s triangles over positions P (as set_smooth_normals): what a
/// parameter that moves vertices within a mesh (heights, displacement) recomputes, in T.
template <class T>
void recompute_smooth_normals(const Mesh& mesh, const std::vector<Vec3<T>>& P, std::vector<Vec3<T>>& N);

/// Every parameter of a scene, in a stable order.
std::vector<Parameter> list_parameters(const Scene& scene);
/// The parameter with this name; throws std::runtime_error naming it (and listing similar ones) if absent.
Parameter find_parameter(const Scene& scene, const std::string& name);
/// The parameters a comma-separated list names, in the list's order (and list_parameters' order within an
/// item): each item a name or a shell-style glob (`*`, `?`, `[…]`, as fnmatch). Throws naming the item
/// that matches nothing, a parameter two items select, or an empty list.
std::vector<Parameter> find_parameters(const Scene& scene, const std::string& list);

/// Moves state (lifted from scene at θ₀) to parameter value theta.
template <class T>
void apply_parameter(const Scene& scene, const Parameter& p, const T& theta, SceneState<T>& state);

/// Moves state (lifted from scene at θ₀) to θ₀ + x, x[i] the value of params[i]: the shapes first (grid
/// controls in one pass over each mesh, its normals recomputed once), then rotations, scales and the other
/// kinds, then translations, each stage in the parameters' order. The same values as apply_parameter on
/// each parameter in that order.
void apply_parameters(const Scene& scene, std::span<const Parameter> params, std::span<const double> x,
                      SceneState<double>& state);

/// The scene state at θ₀ + theta for parameter p (p may be null: the θ₀ state).
template <class T>
SceneState<T> scene_state_at(const Scene& scene, const Parameter* p, const T& theta) {
  SceneState<T> s = lift<T>(scene);
  if (p) apply_parameter(scene, *p, theta, s);
  return s;
}

/// Seeds params[k] as derivative component k of T (a Jet of at least params.size() components; the others
/// stay zero) in s, which is at θ₀. The parameters are applied one after another, each at θ = 0: the
/// composition's derivative along params[k] is params[k]'s own tangent, the others being the identity at 0.
/// Throws std::logic_error if T has fewer components than there are parameters.
template <class T>
void seed_parameters(const Scene& scene, std::span<const Parameter> params, SceneState<T>& s);

/// The θ₀ state with params seeded (seed_parameters).
template <class T>
SceneState<T> scene_state_seeded(const Scene& scene, std::span<const Parameter> params) {
  SceneState<T> s = lift<T>(scene);
  seed_parameters(scene, params, s);
  return s;
}

}  // namespace vg
