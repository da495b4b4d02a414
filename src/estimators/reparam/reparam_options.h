#pragma once
// Settings of the reparameterization estimator (paper §6; defaults of the authors' implementation).

namespace vg {

struct ReparamOptions {
  int aux_rays = 4;     ///< auxiliary rays per small-support integral (pixel, emitter, BSDF), 1–8
  double kappa = 1000;  ///< vMF concentration of the convolution kernel (§4.2)
  double roughness_threshold = 0.15;  ///< α above which a BSDF integral is convolved (diffuse always is)
  bool control_variates = true;       ///< path-pair control variates (§5.3–5.4)
  bool convolution = true;            ///< spherical convolution of large-support BSDF integrals (§4.2)
  /// Reparameterize the pixel integral (§4.1). Off in `hybrid`, where primary edge sampling supplies the
  /// pixel integral's boundary term instead: the camera ray is then a plain detached ray, weight 1.
  bool pixel = true;
  /// Convolve emitter integrals over the emitter's uv square (emitter_kernel.h; §4.2 as §6 suggests for
  /// emitters of large solid angle), kernel width 1/√κ radians at the emitter's centre; applies when every
  /// emitter is a rectangle. Off by default: it removes the bias of a wide light's shadow but its kernel
  /// weight adds variance, which costs more than that bias at the low sample counts of an optimization.
  bool emitter_convolution = false;
  /// Add the term of a uniform planar light's own border (light_border.h), which rotated light samples cross:
  /// without it the shadows of such lights lose most of their boundary term.
  bool light_border = true;
  /// With emitter_convolution: shadow rays on a ring around the outer sample that only look for occluders.
  int emitter_search_rays = 6;
  /// Light samples (without emitter_convolution): shadow rays to points of the lights, drawn independently of
  /// the samples, that only look for occluders, traced where at most one sample was occluded.
  int light_search_rays = 4;
  /// Light samples (without emitter_convolution): rotate each to follow the occluder hit most nearly tangent
  /// to its shadow ray (most_grazing_occluder, as the emitter convolution does) instead of the mean of the
  /// hits (the public implementation's). The mean also moves with occluder points below the silhouette, on
  /// which no shadow outline depends.
  bool grazing_light_occluder = false;
};

}  // namespace vg
