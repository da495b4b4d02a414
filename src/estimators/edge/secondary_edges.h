#pragma once
// The secondary boundary term of edge sampling (Li et al. 2018): at every path vertex x, one point on an edge
// that can be a discontinuity of what x sees (silhouettes from x, creases of flat-shaded meshes), sampled
// uniformly in arc length over the edges' projections on the sphere of directions at x; the integrand
// f(ω) = L(ω) ρ(ω) cos is evaluated just either side of the edge's great circle, times the circle's normal
// velocity from the Jet endpoints and shading point. Edges are chosen by the edge hierarchy (edge_tree.h)
// or, for reference, by a linear scan; both with an exact pdf.
#include "core/image.h"
#include "core/parallel_tiles.h"
#include "estimators/edge/edge_set.h"
#include "estimators/edge/primary_edges.h"
#include "scene/accel.h"
#include "scene/scene_state.h"

namespace vg {

class EdgeTree;

/// Adds the secondary boundary term (samples_per_pixel paths per pixel, one edge sample per vertex) to the
/// gradient; edges come from the hierarchy `tree` (edge_tree.h, built over `set`), or from a linear scan by
/// arc length when it is null (the exact reference). Per-pixel sums in a fixed order: deterministic for any
/// thread count.
/// The term of the state's derivative component k goes to gradients[k], k < gradients.size(), all from the
/// same edge samples (each gives every component's term).
template <class T>
void add_secondary_boundary(const Scene& scene, const EdgeSet& set, const EdgeTree* tree,
                            const SceneState<T>& state, const SceneState<double>& state0, const Accel& accel,
                            int samples_per_pixel, uint64_t seed, const TileOptions& tiles,
                            std::span<Image> gradients, RenderStats& stats,
                            const AdjointSink* adjoint = nullptr);

/// The arc-length distribution over the edges seen from x (exposed for tests): candidates and their CDF.
struct EdgeArcs {
  std::vector<int> edge;    ///< indices into EdgeSet::edges
  std::vector<double> cdf;  ///< normalised cumulative arc length
  double total = 0;         ///< Σ arc lengths (radians)
  /// Edges that can be a discontinuity of what x sees. With `above` set, edges entirely below the plane
  /// through x with that normal are left out: a reflecting surface integrates nothing there, so they
  /// contribute zero.
  void build(const Scene& scene, const EdgeSet& set, const Vec3d& x, const Vec3d* above = nullptr);
  /// Picks an edge for u; returns its index in `edge` (pdf = arc / total).
  size_t pick(double u) const;
};

}  // namespace vg
