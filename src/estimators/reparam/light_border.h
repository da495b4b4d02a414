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
// sampled here by arc length with one shadow ray for its visibility. The outline is
// found by a scan of the light mesh's edges: cheap for rectangles and disks, linear in the edges of a
// sphere light.
#include <algorithm>
#include <boost/container/small_vector.hpp>
#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "core/vec3.h"
#include "scene/scene.h"

namespace vg {

class LightBorder {
  struct Edge {
    uint32_t a, b;
    int t0, t1;  ///< the triangles on either side; t1 = −1 on the mesh's boundary
  };

 public:
  /// The edges of an emitter's mesh at θ₀ with their triangles (coincident vertices welded).
  explicit LightBorder(const Mesh& mesh) : positions_(mesh.positions) {
    const std::vector<uint32_t> weld = weld_coincident_vertices(mesh.positions);
    std::map<std::pair<uint32_t, uint32_t>, size_t> index;  // welded edge → its entry in edges_
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const Vec3d c = cross(positions_[tri[1]] - positions_[tri[0]], positions_[tri[2]] - positions_[tri[0]]);
      normals_.push_back(normalize(c));
      points_.push_back(positions_[tri[0]]);
      centroid_ += (positions_[tri[0]] + positions_[tri[1]] + positions_[tri[2]]) / 3.0;
      for (int i = 0; i < 3; ++i) {
        const uint32_t a = tri[i], b = tri[(i + 1) % 3];
        const auto [it, added] = index.try_emplace(std::minmax(weld[a], weld[b]), edges_.size());
        if (added)
          edges_.push_back({a, b, int(t), -1});
        else
          edges_[it->second].t1 = int(t);
      }
    }
    if (!mesh.triangles.empty()) centroid_ = centroid_ / double(mesh.triangles.size());
  }

  /// A point of the outline seen from x: its direction, the outline's outward normal ν there, the distance
  /// to it, the triangle on the light's side of it, and the density per unit arc length. None if x sees no
  /// outline (it is behind the light).
  struct Sample {
    Vec3d w, nu;
    double distance, pdf;
    int triangle;
    uint32_t a, b;  ///< the edge's vertices
    double t;       ///< the point is a (1 − t) + b t
  };
  std::optional<Sample> sample(const Vec3d& x, double u_edge, double u_arc) const {
    // The outline: boundary edges of a face x sees the front of, and edges between a face seen from the front
    // and one seen from the back (the silhouette of a closed light).
    boost::container::small_vector<std::pair<size_t, double>, 64> outline;  // edge, arc
    double total = 0;
    for (size_t i = 0; i < edges_.size(); ++i) {
      const Edge& e = edges_[i];
      const bool front0 = faces(e.t0, x), front1 = e.t1 >= 0 && faces(e.t1, x);
      if (front0 == front1 && e.t1 >= 0) continue;
      if (e.t1 < 0 && !front0) continue;
      const double a = arc(x, e);
      if (!(a > 1e-12)) continue;
      outline.push_back({i, a});
      total += a;
    }
    if (outline.empty()) return std::nullopt;
    double target = u_edge * total;
    size_t k = 0;
    while (k + 1 < outline.size() && target >= outline[k].second) target -= outline[k++].second;
    const Edge& e = edges_[outline[k].first];
    const double a = outline[k].second;
    const Vec3d w0 = normalize(positions_[e.a] - x), w1 = normalize(positions_[e.b] - x);
    Sample s;
    s.w =
        normalize(w0 * (std::sin((1 - u_arc) * a) / std::sin(a)) + w1 * (std::sin(u_arc * a) / std::sin(a)));
    // The normal of the edge's great circle, turned away from the light's inside.
    s.nu = normalize(cross(w0, w1));
    if (dot(s.nu, centroid_ - x) > 0) s.nu = -s.nu;
    // The point of the edge in direction w (closest points of the two lines).
    const Vec3d d = positions_[e.b] - positions_[e.a], r = positions_[e.a] - x;
    const double denom = dot(d, d) - dot(d, s.w) * dot(d, s.w);
    const double t =
        denom > 1e-300 ? std::clamp((dot(d, s.w) * dot(s.w, r) - dot(d, r)) / denom, 0.0, 1.0) : 0.5;
    s.distance = length(positions_[e.a] + d * t - x);
    s.a = e.a, s.b = e.b, s.t = t;
    s.pdf = 1 / total;
    s.triangle = faces(e.t0, x) ? e.t0 : e.t1;
    return s;
  }

 private:
  bool faces(int t, const Vec3d& x) const { return dot(normals_[t], x - points_[t]) > 0; }
  double arc(const Vec3d& x, const Edge& e) const {
    return std::acos(
        std::clamp(dot(normalize(positions_[e.a] - x), normalize(positions_[e.b] - x)), -1.0, 1.0));
  }
  const std::vector<Vec3d>& positions_;
  std::vector<Edge> edges_;
  std::vector<Vec3d> normals_, points_;  ///< per triangle: unit normal, a vertex
  Vec3d centroid_;
};

}  // namespace vg
