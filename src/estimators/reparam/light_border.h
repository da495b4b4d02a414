#pragma once
// The outline of a uniform planar area light seen from a shading point, as a static discontinuity the
// reparameterization knows about. Rotating the light samples to follow an occluder (Eq. 15) moves them across
// the light's own border; a smooth emitter sends nothing there (paper §6), a uniform one jumps from L to 0,
// and that jump then moves through the reparameterized integral with no boundary term for it. With Ω(θ) the
// light's solid angle seen from the shading point x(θ), the samples drawn over Ω(θ₀) and rotated by R, the
// term missing from the derivative is
//     ∂ ∫_{R⁻¹Ω(θ)} g(Rω) dω  −  ∂ ∫_{Ω(θ₀)} g(Rω) dω  =  ∮_∂Ω g(ω) (∂ω_y − ∂R ω) · ν dℓ,
// ω_y(θ) the direction from x(θ) to the outline's point y(θ), ν the outline's outward normal in the sphere's
// tangent plane, dℓ its arc length: an integral over a known curve (it moves only with x or the light),
// sampled here by arc length with one shadow ray for its visibility. The light mesh's edges are drawn from
// the edge estimator's hierarchy (edge_tree.h, exact pdf), built over that mesh alone: logarithmic in the
// edges of a sphere light.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "estimators/edge/edge_set.h"
#include "estimators/edge/edge_tree.h"

namespace vg {

class LightBorder {
 public:
  /// The emitter mesh's edges (welded, coplanar ones dropped) and their hierarchy, at θ₀.
  LightBorder(const Scene& scene, int mesh)
      : scene_(&scene),
        set_(std::make_unique<EdgeSet>(extract_edges(scene, mesh))),
        tree_(std::make_unique<EdgeTree>(scene, *set_)) {
    for (const Vec3d& p : scene.meshes[mesh].positions) centroid_ += p;
    centroid_ = centroid_ / double(std::max<size_t>(1, scene.meshes[mesh].positions.size()));
  }

  /// A point of the outline seen from x: its direction, the outline's outward normal ν there, the distance
  /// to it, the normal of the light's face beside it, the density per unit arc length, and the point as
  /// a (1 − t) + b t on the edge's vertices. None when the edge drawn is no outline (a crease, or x sees
  /// no face of the light: the draw is then worth zero) or x sees no edge.
  struct Sample {
    Vec3d w, nu, face_normal;
    double distance, pdf;
    uint32_t a, b;
    double t;
  };
  std::optional<Sample> sample(const Vec3d& x, double u_edge, double u_arc) const {
    const EdgeTree::Pick pick = tree_->sample(x, nullptr, u_edge);
    if (pick.edge < 0 || !(pick.pdf > 0)) return std::nullopt;
    const MeshEdge& e = set_->edges[pick.edge];
    const auto& P = scene_->meshes[e.mesh].positions;
    // The outline: a boundary edge of a face x sees the front of, or an edge between a face seen from the
    // front and one from the back (the silhouette of a closed light).
    const bool front0 = dot(e.n0, x - P[e.v0]) > 0, front1 = !e.boundary && dot(e.n1, x - P[e.v0]) > 0;
    if (e.boundary ? !front0 : front0 == front1) return std::nullopt;
    const Vec3d w0 = normalize(P[e.v0] - x), w1 = normalize(P[e.v1] - x);
    const double a = std::acos(std::clamp(dot(w0, w1), -1.0, 1.0));
    if (!(a > 1e-12)) return std::nullopt;
    Sample s;
    s.w =
        normalize(w0 * (std::sin((1 - u_arc) * a) / std::sin(a)) + w1 * (std::sin(u_arc * a) / std::sin(a)));
    s.face_normal = front0 ? e.n0 : e.n1;
    // The normal of the edge's great circle, turned away from the light's inside (its centroid: right for
    // the convex and planar lights the scenes have).
    s.nu = normalize(cross(w0, w1));
    if (dot(s.nu, centroid_ - x) > 0) s.nu = -s.nu;
    // The point of the edge in direction w (closest points of the two lines).
    const Vec3d d = P[e.v1] - P[e.v0], r = P[e.v0] - x;
    const double denom = dot(d, d) - dot(d, s.w) * dot(d, s.w);
    const double t =
        denom > 1e-300 ? std::clamp((dot(d, s.w) * dot(s.w, r) - dot(d, r)) / denom, 0.0, 1.0) : 0.5;
    s.distance = length(P[e.v0] + d * t - x);
    s.a = e.v0, s.b = e.v1, s.t = t;
    s.pdf = pick.pdf / a;
    return s;
  }

 private:
  const Scene* scene_;
  std::unique_ptr<EdgeSet> set_;  ///< on the heap: the tree keeps a reference to it
  std::unique_ptr<EdgeTree> tree_;
  Vec3d centroid_;
};

}  // namespace vg
