#pragma once
// Settings of the reparameterization estimator (paper §6; defaults of the authors' implementation).

namespace vg {

struct ReparamOptions {
  int aux_rays = 4;     ///< auxiliary rays per small-support integral (pixel, emitter, BSDF), 1–8
  double kappa = 1000;  ///< vMF concentration of the convolution kernel (§4.2)
  double roughness_threshold = 0.15;  ///< GGX α above which a BSDF integral is convolved (diffuse always is)
  bool control_variates = true;       ///< path-pair control variates (§5.3–5.4)
  bool convolution = true;            ///< spherical convolution of large-support BSDF integrals (§4.2)
  /// Reparameterize the pixel integral (§4.1). Off in `hybrid`, where primary edge sampling supplies the
  /// pixel integral's boundary term instead: the camera ray is then a plain detached ray, weight 1.
  bool pixel = true;
  /// Emitter integrals follow the occluder hit most nearly tangent to its shadow ray (the sampled point
  /// nearest the occluder's silhouette) instead of the mean of the hits, which the public implementation
  /// used; see most_grazing_occluder (occluder.h).
  bool grazing_emitter_occluder = false;
};

}  // namespace vg
