#pragma once
// What every integral of a reparameterized path reads (docs/design.md § reparam): the scene at θ (in T) and
// at θ₀ (in double), the accelerator, the options, the random-dimension layout, the per-integral scratch
// arrays, and the auxiliary rays' tracing; the vertex a path has reached and what the path carries between
// vertices; and the one fork between evaluating an integral in T and, where it is constant in θ, in double.
#include <algorithm>
#include <boost/container/static_vector.hpp>
#include <optional>
#include <span>
#include <type_traits>

#include "core/rng.h"
#include "estimators/reparam/emitter_kernel.h"
#include "estimators/reparam/hemisphere_correction.h"
#include "estimators/reparam/light_border.h"
#include "estimators/reparam/occluder.h"
#include "estimators/reparam/reparam_options.h"
#include "estimators/reparam/rotation.h"
#include "render/bsdf.h"
#include "render/constant_in_theta.h"
#include "render/pixel_filter.h"
#include "render/shading.h"
#include "scene/accel.h"
#include "scene/reintersect.h"

namespace vg {

namespace reparam_dims {
// Dimensions of the per-path stream (Stream::kPair): what the two paths of a pair do not share.
constexpr uint32_t kPixel = 0;  // 2 per auxiliary camera ray
constexpr uint32_t kFirstBounce = 64, kPerBounce = 64;
constexpr uint32_t kLightSamples = 0;  // 4 per light sample
constexpr uint32_t kBsdfSamples = 32;  // 3 per BSDF / vMF sample
constexpr uint32_t kSearchTurn = 56;   // the turn of the emitter convolution's ring of search rays
constexpr uint32_t kLightBorder = 57;  // 3: the light, the border edge, the point along it
inline uint32_t bounce(int depth, uint32_t offset) { return kFirstBounce + depth * kPerBounce + offset; }
// The emitter integral's search rays (4 each, as a light sample): a block of their own above every bounce's.
constexpr uint32_t kLightSearchBase = 1u << 24;
inline uint32_t light_search(int depth, int k) { return kLightSearchBase + depth * kPerBounce + 4 * k; }
}  // namespace reparam_dims

constexpr int kMaxAuxRays = 8;
constexpr int kMaxEmitterSearchRays = 16;  // also the bound of the light samples' search rays

/// Per-integral arrays (the auxiliary rays' hits, light samples): on the stack, as many as any option allows
/// (the CLI bounds both counts). As std::vector they cost a dozen heap allocations per sample, 2–3 % of a
/// reparam render; as small_vector the capacity checks of push_back another 1.4 %.
template <class V>
using Scratch = boost::container::static_vector<V, kMaxAuxRays + kMaxEmitterSearchRays>;
/// A Scratch as a span.
template <class V>
std::span<const V> view(const Scratch<V>& s) {
  return {s.data(), s.size()};
}

/// One auxiliary ray of an integral, for slot `slot` of its arrays.
struct AuxRay {
  Ray ray;
  int slot;
};

/// The values of auxiliary hits, for an integral evaluated in double.
template <class T>
Scratch<AuxHit<double>> values_of(std::span<const AuxHit<T>> aux) {
  Scratch<AuxHit<double>> out(aux.size());
  for (size_t i = 0; i < aux.size(); ++i)
    out[i] = {aux[i].hit, aux[i].object, value(aux[i].p), value(aux[i].n)};
  return out;
}

/// The rays that choose the occluder for sample 0: all but sample 0 itself (when there are others). A
/// rotation that depends on where the sample it rotates landed breaks E[∂W/∂θ] = 0, which biases both the
/// estimate and its control variate; the reference implementation likewise kept its own samples apart.
template <class U>
std::span<const AuxHit<U>> others(std::span<const AuxHit<U>> aux) {
  return aux.size() < 2 ? aux : aux.subspan(1);
}

/// The rotation that follows the occluder c chose, seen from x (the identity when none was found); given the
/// direction of the one straight edge it makes (footprint_edge.h), only its motion across that edge.
template <class U>
Rotation<U> follow(const Vec3<U>& x, const OccluderChoice<U>& c, const std::optional<Vec3d>& edge = {}) {
  if (c.which == OccluderCase::kNone) return Rotation<U>::identity();
  return edge ? rotation_following_across(x, c.p, *edge) : rotation_following(x, c.p);
}

/// The rotation of a BSDF integral's sample 0: the identity when the other rays all met one plane of one
/// object (on_one_plane: the kernel holds none of its edges, and following a point of it as x moves would
/// only give the kernel's weight a derivative, κ (μ − ω) · ∂(Rμ), that is noise); else the occluder's motion.
template <class U>
Rotation<U> rotation_of_sample0(const Vec3<U>& x, std::span<const AuxHit<U>> aux) {
  const std::span<const AuxHit<U>> finders = others(aux);
  if (on_one_plane(finders)) return Rotation<U>::identity();
  return follow(x, choose_occluder(x, finders));
}

/// A uniform area light and its outline, for the light-border term (light_border_term.h).
struct LightOutline {
  int emitter;
  LightBorder outline;
};

template <class T>
struct ReparamContext {
  /// state0 is the scene at θ₀ in double: detached sampling decisions need no derivatives and are made there.
  ReparamContext(const Scene& scene, const SceneState<T>& state, const SceneState<double>& state0,
                 const Accel& accel, const PixelFilter& filter, const ReparamOptions& options,
                 const HemisphereCorrection& correction)
      : scene(scene),
        state(state),
        state0(state0),
        accel(accel),
        filter(filter),
        opt(options),
        correction(correction),
        moves(moving_meshes(state)),
        only_geometry_moves(vg::only_geometry_moves(state)) {
    // Uniform area lights: their outline is a discontinuity of the emitter integral that the rotations do
    // not follow (light_border.h).
    if (opt.light_border)
      for (size_t i = 0; i < scene.emitters.size(); ++i) {
        const Emitter& e = scene.emitters[i];
        if (e.type != EmitterType::kArea) continue;
        borders.push_back({int(i), LightBorder(scene, e.mesh)});
      }
    // Emitter integrals are convolved when every emitter is a rectangle (the choice of emitter is then the
    // outer sample's); otherwise they are all left as light samples.
    if (!opt.emitter_convolution) return;
    for (const Emitter& e : scene.emitters) {
      const std::optional<EmitterPlane> plane = emitter_rectangle(scene, e, state0.positions[e.mesh]);
      if (!plane) {
        planes.clear();
        return;
      }
      planes.push_back(*plane);
    }
  }

  /// Records a hit of a detached direction as a point attached to the surface (fixed barycentrics, vertices
  /// in T), so that it moves with the object as P(θ) must (§4.3), unlike a point sliding along the ray. Its
  /// normal is in T for the integrals whose occluder point moves with the tangent planes (choose_occluder);
  /// with kValueOnly it is the same normal as a constant, for the emitter integrals, which read its value
  /// only (an adjoint pass then records no tape operations for it: 24 per hit on a moving mesh).
  enum class AuxNormals { kDifferentiated, kValueOnly };
  void record(const RayHit& rh, AuxHit<T>& aux, AuxNormals normals) const {
    if (!rh.hit()) return;
    aux.hit = true;
    aux.object = rh.mesh;
    if (moves[rh.mesh] && normals == AuxNormals::kDifferentiated) {
      surface_position(scene, state, rh.mesh, rh.triangle, rh.b1, rh.b2, aux.p, aux.n);
      return;
    }
    Vec3d p, n;  // in double, without the Jet arithmetic: the normal, and the point on a still mesh
    surface_position(scene, state0, rh.mesh, rh.triangle, rh.b1, rh.b2, p, n);
    aux.p = moves[rh.mesh] ? surface_position(scene, state, rh.mesh, rh.triangle, rh.b1, rh.b2) : Vec3<T>(p);
    aux.n = Vec3<T>(n);
  }

  /// The scene in U: the Jet state for U = T, the θ₀ state for double (the same values wherever an integral
  /// evaluated in double looks: still meshes, materials, emitters and camera).
  template <class U>
  const SceneState<U>& state_of() const {
    if constexpr (std::is_same_v<U, T>)
      return state;
    else
      return state0;
  }

  /// No auxiliary ray of the integral met a mesh the parameter moves.
  bool found_only_still(const Scratch<RayHit>& hits) const {
    for (const RayHit& h : hits)
      if (h.hit() && moves[h.mesh]) return false;
    return true;
  }

  /// A shading point (position, normals, outgoing direction) and path weights that carry no derivative: what
  /// an integral's evaluation reads besides its auxiliary rays' hits.
  bool constant_vertex(const SurfaceHit<T>& hit, const ShadingFrame<T>& sf, const Vec3<T>& beta,
                       const T& W) const {
    return only_geometry_moves && !has_derivative(hit.p) && !has_derivative(sf.ng) &&
           !has_derivative(sf.ns) && !has_derivative(sf.wo) && !has_derivative(beta) && !has_derivative(W);
  }

  /// The auxiliary rays of one integral, all known before any is traced, as packets of four (they leave one
  /// point in nearby directions): ray i's hit goes to hits[slot] and, recorded, to aux[slot].
  void trace_aux_rays(const Scratch<AuxRay>& batch, Scratch<AuxHit<T>>& aux, Scratch<RayHit>& hits,
                      uint64_t& rays, AuxNormals normals = AuxNormals::kDifferentiated) const {
    for (size_t i = 0; i < batch.size(); i += 4) {
      const int count = int(std::min<size_t>(4, batch.size() - i));
      Ray packet[4];
      RayHit found[4];
      for (int k = 0; k < count; ++k) packet[k] = batch[i + k].ray;
      accel.intersect(packet, count, found);  // a packet from Accel::kMinPacket rays up
      rays += count;
      for (int k = 0; k < count; ++k) {
        const int slot = batch[i + k].slot;
        hits[slot] = found[k];
        record(found[k], aux[slot], normals);
      }
    }
  }

  const Scene& scene;
  const SceneState<T>& state;
  const SceneState<double>& state0;
  const Accel& accel;
  const PixelFilter& filter;
  const ReparamOptions& opt;
  const HemisphereCorrection& correction;
  std::vector<char> moves;            ///< per mesh: whether the parameter moves it (moving_meshes)
  bool only_geometry_moves;           ///< θ moves mesh vertices only: integrals constant in θ go in double
  std::vector<EmitterPlane> planes;   ///< per emitter when emitter integrals are convolved, else empty
  std::vector<LightOutline> borders;  ///< the uniform area lights (with light_border)
};

/// The shading point at θ₀ (double): what detached sampling decisions look at.
struct Detached {
  const Bsdf<double>& bsdf;
  const SurfaceHit<double>& hit;  ///< position and normals only
  ShadingFrame<double> sf;
  Vec3d wo_world;
};

/// A shading point in U: the vertex in T, or its detached copy in double.
template <class U>
struct ShadingPoint {
  const SurfaceHit<U>& hit;
  const ShadingFrame<U>& sf;
  const Bsdf<U>& bsdf;
  const Vec3<U>& wo_world;
};

/// The vertex a path has reached (the path loop's own variables, by reference): its shading point in T and
/// at θ₀, and the path's two random streams (the pair's shared one and this path's own).
template <class T>
struct Vertex {
  const SurfaceHit<T>& hit;
  const ShadingFrame<T>& sf;
  const Bsdf<T>& bsdf;
  const Vec3<T>& wo_world;
  const Detached& at0;
  const SampleRng& shared;
  const SampleRng& own;
  int depth;

  /// The shading point in U (T, or double: the detached copy).
  template <class U>
  ShadingPoint<U> in() const {
    if constexpr (std::is_same_v<U, T>)
      return {hit, sf, bsdf, wo_world};
    else
      return {at0.hit, at0.sf, at0.bsdf, at0.wo_world};
  }
};

/// What a path carries from vertex to vertex: its next ray, throughput, weight (the product of its
/// integrals' W, Eq. 15) and the BSDF density of its last segment (for MIS at the next vertex).
template <class T>
struct PathState {
  Vec3<T> origin, dir, beta;
  T W;
  T prev_bsdf_pdf{0.0};
};

/// The one fork of "constant in θ" (render/constant_in_theta.h) for a vertex's integrals: where the vertex
/// and the path's weights carry no derivative and the integral's auxiliary rays met only still meshes
/// (`constant`), the integral is evaluated in double, else in T. `eval` is written once, generic in U:
/// eval(shading point in U, auxiliary hits in U, U{}).
template <class T, class Eval>
decltype(auto) evaluate_where_constant(bool constant, const Vertex<T>& v, std::span<const AuxHit<T>> aux,
                                       const Eval& eval) {
  return evaluate_in_double_where<T>(constant, [&](auto tag) {
    using U = decltype(tag);
    if constexpr (std::is_same_v<U, T>) {
      return eval(v.template in<T>(), aux, tag);
    } else {
      const Scratch<AuxHit<double>> aux0 = values_of(aux);
      return eval(v.template in<double>(), view(aux0), tag);
    }
  });
}

}  // namespace vg
