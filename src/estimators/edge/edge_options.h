#pragma once
// Settings of the edge-sampling estimator.

namespace vg {

struct EdgeOptions {
  int primary_spp = 0;    ///< primary edge samples per pixel (0: the same as --spp)
  bool primary = true;    ///< the primary boundary term (switchable off for experiments)
  int secondary_spp = 0;  ///< secondary-edge paths per pixel (0: the same as --spp)
  bool secondary = true;  ///< the secondary boundary term
  /// Secondary edges from the edge hierarchy (edge_tree.h: cost ~ log #edges); off: a linear scan by arc
  /// length over every edge (exact and lower variance per sample, but cost ~ #edges: a reference for small
  /// scenes).
  bool hierarchy = true;
};

}  // namespace vg
