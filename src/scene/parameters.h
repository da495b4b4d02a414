#pragma once
// Differentiable scene parameters (DESIGN.md § Parameters). A parameter is a curve θ ↦ scene with θ₀ = 0:
// apply_parameter() moves a SceneState<T> to θ. With T = double it is exact (finite differences); with
// T = Jet and θ seeded as a dual variable, the same code yields the tangent at θ₀ (vertex velocities,
// light velocity, material derivative), so apply and tangent cannot disagree.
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
};

struct Parameter {
  std::string name;
  ParamKind kind;
  int target = -1;  ///< mesh, material or emitter index
  int axis = 0;     ///< 0, 1, 2 for x, y, z; the control node j·nx + i for kHeightControl
  /// True when θ moves a visibility discontinuity (silhouettes, shadows): naive AD misses a term.
  bool moves_discontinuity = false;
  std::string unit;  ///< what one unit of θ is
};

/// Bilinear hat weight of control node `node` (j · nx + i) of a heightfield's control grid at uv: how far
/// <object>.height.<i>.<j> lifts a vertex there, per unit of θ.
double control_weight(const HeightControls& hc, int node, const Vec2d& uv);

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

/// The scene state at θ₀ + theta for parameter p (p may be null: the θ₀ state).
template <class T>
SceneState<T> scene_state_at(const Scene& scene, const Parameter* p, const T& theta) {
  SceneState<T> s = lift<T>(scene);
  if (p) apply_parameter(scene, *p, theta, s);
  return s;
}

/// The θ₀ state with params[k] seeded as derivative component k of T (a Jet of at least params.size()
/// components; the others stay zero). The parameters are applied one after another, each at θ = 0: the
/// composition's derivative along params[k] is params[k]'s own tangent, the others being the identity at 0.
template <class T>
SceneState<T> scene_state_seeded(const Scene& scene, std::span<const Parameter> params) {
  if (int(params.size()) > derivative_count<T>::value)
    throw std::logic_error("scene_state_seeded: more parameters than derivative components");
  SceneState<T> s = lift<T>(scene);
  for (size_t k = 0; k < params.size(); ++k)
    apply_parameter(scene, params[k], seed_variable<T>(0.0, int(k)), s);
  return s;
}

}  // namespace vg
