#pragma once
// The scene at several pose parameters at once, as a plain Scene at θ₀: what inverse rendering evaluates
// at every iterate. Each estimator then differentiates one parameter about that scene.
#include <vector>

#include "scene/parameters.h"

namespace vg {

/// Throws std::runtime_error naming the parameter unless optimize can fit it: an object's translate, rotate
/// or scale, a heightfield's or displacement map's control, or an albedo texel.
void check_fit_parameter(const Parameter& p);

/// `base` with every parameter ps[i] moved to x[i] (any kind: materials, emitters and the camera are set
/// from the moved state too): height and displacement controls first (they add up), then rotations and
/// scales about each object's own centre, then translations, so the result is the rigid pose (R, t) whatever
/// the order of ps. The moved objects' centres (the pivots of the next derivatives) move with their
/// translation, so the derivative of a parameter about this scene is the derivative of the pose map at x:
/// exactly for translations and one rotation axis, to first order for rotations about several axes, and (1 +
/// x) times it for a scale (which fit.cpp divides out).
Scene scene_at(const Scene& base, const std::vector<Parameter>& ps, const std::vector<double>& x);

}  // namespace vg
