#pragma once
// The primary boundary term of edge sampling (Li et al. 2018): points sampled on the image-space projections
// of the edges that can be discontinuities seen from the camera, proportionally to projected length; radiance
// traced just either side; (L⁻ − L⁺) times the edge's normal velocity in image space (from the Jet tangents
// of its endpoints), splatted through the pixel filter.
#include <span>
#include <vector>

#include "core/image.h"
#include "core/parallel_tiles.h"
#include "estimators/edge/edge_set.h"
#include "render/adjoint.h"
#include "render/render_image.h"
#include "scene/accel.h"
#include "scene/scene_state.h"

namespace vg {

/// One candidate edge clipped to the (filter-extended) image: a segment a → b in pixels, and the range of the
/// 3-D edge it covers.
struct ProjectedEdge {
  int edge = -1;  ///< index into EdgeSet::edges
  Vec2d a, b;     ///< image-space endpoints, pixels from the top-left corner
  double length = 0;
};

/// The silhouette and shading edges seen from the camera, projected and clipped, with a CDF by length.
struct PrimaryEdgeSampler {
  std::vector<ProjectedEdge> edges;
  std::vector<double> cdf;  ///< normalised cumulative lengths
  double total_length = 0;

  PrimaryEdgeSampler(const Scene& scene, const EdgeSet& set);
  bool empty() const { return edges.empty(); }
  /// The edge for u ∈ [0, 1); pdf of picking it is length / total_length.
  const ProjectedEdge& pick(double u) const;
};

/// state0 is the scene at θ₀ in double (the side radiances). Adds the primary boundary term of the Jet
/// state's derivative component k to gradients[k], k < gradients.size() (and nothing to the primal), with
/// samples_per_pixel × W × H samples: every sample gives each component's term from one pair of side
/// radiances. Deterministic for any thread count; component k's image is the same whatever else the state
/// carries. A sample whose term for component k is not finite is dropped from that image and counted in
/// stats.nonfinite_derivative[k]. With T = Sparse (the adjoint pass) `gradients` is empty and each sample's
/// term, times the filter and the adjoint of each pixel it reaches, goes to adjoint->gradient instead.
template <class T>
void add_primary_boundary(const Scene& scene, const EdgeSet& set, const SceneState<T>& state,
                          const SceneState<double>& state0, const Accel& accel, int samples_per_pixel,
                          uint64_t seed, const TileOptions& tiles, std::span<Image> gradients,
                          RenderStats& stats, const AdjointSink* adjoint = nullptr);

}  // namespace vg
