#pragma once
// Settings of the edge-sampling estimator.

namespace vg {

struct EdgeOptions {
  int primary_spp = 0;    ///< primary edge samples per pixel (0: the same as --spp)
  bool primary = true;    ///< the primary boundary term (switchable off for experiments)
  int secondary_spp = 0;  ///< secondary-edge paths per pixel (0: the same as --spp)
  bool secondary = true;  ///< the secondary boundary term
  /// Secondary edges from the edge hierarchy (log cost, but it still loses most of its samples to nodes with
  /// no discontinuity: experimental); off: the linear scan by arc length (exact, the default).
  bool hierarchy = false;
};

}  // namespace vg
